//! Bounds on what a guest hands back: every string in a result is cut to the text
//! limit and a whole result to the report limit, so a skill cannot make the host keep
//! (and store, and send to every event subscriber) megabytes per step.

/// Cuts `s` to at most `max` bytes at a character boundary, saying how much was cut.
pub(crate) fn text(mut s: String, max: usize) -> String {
    if s.len() <= max {
        return s;
    }
    let total = s.len();
    let mut cut = max;
    while !s.is_char_boundary(cut) {
        cut -= 1;
    }
    s.truncate(cut);
    s.push_str(&format!(" …[cut: {total} bytes]"));
    s
}

/// A byte budget shared by the parts of one result.
pub(crate) struct Room {
    left: usize,
    text: usize,
    /// Items left out because the budget ran out.
    pub dropped: usize,
}

impl Room {
    /// `report` bytes in all, each text cut at `text` bytes.
    pub fn new(report: usize, text: usize) -> Room {
        Room {
            left: report,
            text,
            dropped: 0,
        }
    }

    /// `s` cut to the text limit and to what is left of the budget.
    pub fn take(&mut self, s: String) -> String {
        let s = text(s, self.text.min(self.left.max(64)));
        self.left = self.left.saturating_sub(s.len());
        s
    }

    /// Whether another item fits; counts it as dropped if not.
    pub fn fits(&mut self) -> bool {
        if self.left == 0 {
            self.dropped += 1;
            false
        } else {
            true
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_at_a_char_boundary_and_says_so() {
        assert_eq!(text("short".into(), 10), "short");
        let cut = text("ééééé".into(), 3);
        assert!(
            cut.starts_with('é') && cut.ends_with("[cut: 10 bytes]"),
            "{cut}"
        );
    }

    #[test]
    fn a_room_runs_out() {
        let mut r = Room::new(150, 80);
        let first = r.take("x".repeat(200));
        assert_eq!(first.len(), 80 + " …[cut: 200 bytes]".len());
        assert!(r.fits());
        // What is left (150 - 99 = 51 bytes) holds the next item, then nothing.
        assert_eq!(r.take("y".repeat(51)).len(), 51);
        assert!(!r.fits());
        assert_eq!(r.dropped, 1);
    }
}
