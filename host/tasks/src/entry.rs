//! A TOML value that keeps the span of every nested value, so that steps nested in a
//! `foreach`, `if` or `repeat-until` table get line numbers in errors (`toml::Value`
//! keeps none below the top level).

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use std::collections::BTreeMap;
use toml::Spanned;

/// A table of [`Entry`] values, with its span.
pub(crate) type Table = Spanned<BTreeMap<String, Spanned<Entry>>>;

/// One value of a task file.
#[derive(Debug, Clone)]
pub(crate) enum Entry {
    /// A string, number or boolean (a datetime is read as a table and refused later).
    Scalar(toml::Value),
    /// A table, inline or not.
    Table(BTreeMap<String, Spanned<Entry>>),
    /// An array, e.g. of `[[step.do]]` tables.
    Array(Vec<Spanned<Entry>>),
}

impl Entry {
    /// The plain TOML value (nested spans dropped).
    pub(crate) fn to_value(&self) -> toml::Value {
        match self {
            Entry::Scalar(v) => v.clone(),
            Entry::Table(t) => toml::Value::Table(
                t.iter()
                    .map(|(k, v)| (k.clone(), v.get_ref().to_value()))
                    .collect(),
            ),
            Entry::Array(a) => {
                toml::Value::Array(a.iter().map(|v| v.get_ref().to_value()).collect())
            }
        }
    }

    /// "string", "table", ... for messages.
    pub(crate) fn type_str(&self) -> &'static str {
        match self {
            Entry::Scalar(v) => v.type_str(),
            Entry::Table(_) => "table",
            Entry::Array(_) => "array",
        }
    }
}

impl<'de> Deserialize<'de> for Entry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Entry, D::Error> {
        d.deserialize_any(EntryVisitor)
    }
}

struct EntryVisitor;

impl<'de> Visitor<'de> for EntryVisitor {
    type Value = Entry;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a TOML value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Entry, E> {
        Ok(Entry::Scalar(toml::Value::Boolean(v)))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Entry, E> {
        Ok(Entry::Scalar(toml::Value::Integer(v)))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Entry, E> {
        i64::try_from(v)
            .map(|v| Entry::Scalar(toml::Value::Integer(v)))
            .map_err(|_| E::custom(format!("{v} is too large")))
    }

    fn visit_f64<E>(self, v: f64) -> Result<Entry, E> {
        Ok(Entry::Scalar(toml::Value::Float(v)))
    }

    fn visit_str<E>(self, v: &str) -> Result<Entry, E> {
        Ok(Entry::Scalar(toml::Value::String(v.to_string())))
    }

    fn visit_string<E>(self, v: String) -> Result<Entry, E> {
        Ok(Entry::Scalar(toml::Value::String(v)))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Entry, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element::<Spanned<Entry>>()? {
            out.push(v);
        }
        Ok(Entry::Array(out))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Entry, A::Error> {
        let mut out = BTreeMap::new();
        while let Some(k) = map.next_key::<String>()? {
            let v = map.next_value::<Spanned<Entry>>()?;
            out.insert(k, v);
        }
        Ok(Entry::Table(out))
    }
}
