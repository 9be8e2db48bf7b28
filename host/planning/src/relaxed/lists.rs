//! Lists of numbers by index in one allocation (compressed sparse rows).

/// Lists of numbers by index, in one allocation (the layers walk them for every
/// state; one vector per list would cost a pointer chase each).
pub(super) struct Lists {
    /// List `i` is `items[start[i]..start[i + 1]]`.
    start: Vec<u32>,
    pub(super) items: Vec<u32>,
}

impl Lists {
    pub(super) fn new(lists: &[Vec<u32>]) -> Lists {
        let mut start = Vec::with_capacity(lists.len() + 1);
        let mut items = Vec::with_capacity(lists.iter().map(Vec::len).sum());
        start.push(0);
        for l in lists {
            items.extend_from_slice(l);
            start.push(items.len() as u32);
        }
        Lists { start, items }
    }

    /// Where list `i` is in `items`.
    pub(super) fn range(&self, i: u32) -> std::ops::Range<usize> {
        self.start[i as usize] as usize..self.start[i as usize + 1] as usize
    }

    /// List `i`.
    pub(super) fn get(&self, i: u32) -> &[u32] {
        &self.items[self.range(i)]
    }
}
