//! Which hosts a rollout or a goal is for: `all`, `profile=little-helper`,
//! `labels.site=hall-2`, `id=pr2-a`, or several joined by `,` (all must hold).

use crate::FleetError;
use std::collections::BTreeMap;

/// A parsed selector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selector {
    text: String,
    terms: Vec<Term>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Term {
    Profile(String),
    Label(String, String),
    Id(String),
}

impl Selector {
    /// Every host.
    pub fn all() -> Selector {
        Selector {
            text: "all".into(),
            terms: Vec::new(),
        }
    }

    /// Parses `text`.
    pub fn parse(text: &str) -> Result<Selector, FleetError> {
        let text = text.trim();
        if text.is_empty() || text == "all" {
            return Ok(Selector::all());
        }
        let bad = |message: String| FleetError::Selector {
            selector: text.to_string(),
            message,
        };
        let mut terms = Vec::new();
        for term in text.split(',') {
            let (key, value) = term
                .trim()
                .split_once('=')
                .ok_or_else(|| bad(format!("`{term}` is not KEY=VALUE")))?;
            let value = value.trim().to_string();
            if value.is_empty() {
                return Err(bad(format!("`{term}` has no value")));
            }
            terms.push(match key.trim() {
                "profile" => Term::Profile(value),
                "id" => Term::Id(value),
                k => match k.strip_prefix("labels.") {
                    Some(label) if !label.is_empty() => Term::Label(label.to_string(), value),
                    _ => {
                        return Err(bad(format!(
                            "unknown key `{k}` (known: profile, id, labels.NAME)"
                        )));
                    }
                },
            });
        }
        Ok(Selector {
            text: text.to_string(),
            terms,
        })
    }

    /// Whether a host with this id, profile and labels is selected.
    pub fn matches(&self, id: &str, profile: &str, labels: &BTreeMap<String, String>) -> bool {
        self.terms.iter().all(|t| match t {
            Term::Profile(p) => p == profile,
            Term::Id(i) => i == id,
            Term::Label(k, v) => labels.get(k) == Some(v),
        })
    }

    /// The selector as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The selector as a key-value key part (`=` and `.` are allowed in keys; anything
    /// else outside `[-_/A-Za-z0-9]` becomes `_`).
    pub fn key(&self) -> String {
        self.text
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "-_/=.".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

/// Parses `k=v,k=v` labels (`serve --labels`).
pub fn parse_labels(text: &str) -> Result<BTreeMap<String, String>, FleetError> {
    let mut labels = BTreeMap::new();
    for pair in text.split(',').filter(|p| !p.trim().is_empty()) {
        let (k, v) = pair.split_once('=').ok_or_else(|| FleetError::Selector {
            selector: text.to_string(),
            message: format!("label `{pair}` is not KEY=VALUE"),
        })?;
        labels.insert(k.trim().to_string(), v.trim().to_string());
    }
    Ok(labels)
}

/// Whether `id` can be a host id (a key-value key part and a subject token).
pub fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 64
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selectors_parse_and_match() {
        let labels: BTreeMap<String, String> = [("site".to_string(), "hall-2".to_string())].into();
        let s = Selector::parse("profile=little-helper,labels.site=hall-2").unwrap();
        assert!(s.matches("a", "little-helper", &labels));
        assert!(!s.matches("a", "pr2", &labels));
        assert!(!s.matches("a", "little-helper", &BTreeMap::new()));
        assert!(Selector::parse("all").unwrap().matches("x", "pr2", &labels));
        assert!(
            Selector::parse("id=a")
                .unwrap()
                .matches("a", "pr2", &labels)
        );
        let e = Selector::parse("colour=red").unwrap_err().to_string();
        assert!(e.contains("unknown key `colour`"), "{e}");
        assert!(Selector::parse("profile").is_err());
        assert!(Selector::parse("profile=").is_err());
        assert_eq!(
            Selector::parse("labels.site=hall 2").unwrap().key(),
            "labels.site=hall_2"
        );
    }

    #[test]
    fn ids_are_key_and_subject_safe() {
        assert!(valid_id("pr2-a_1"));
        assert!(!valid_id("a.b") && !valid_id("a b") && !valid_id("") && !valid_id("a*"));
    }
}
