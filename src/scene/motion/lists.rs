//! Per-vertex lists of varying length (a vertex's joint influences, its morph-target
//! deltas) stored flat: two allocations for the whole model instead of one per vertex,
//! and renumbered the same way as the vertices when flat shading splits them or the
//! builder drops and reorders them.

/// One list of `T` per vertex, in vertex order.
#[derive(Clone, Debug, PartialEq)]
pub struct Lists<T> {
    /// `start[v]..start[v + 1]` is vertex `v`'s range of `items`; one longer than the
    /// number of lists.
    start: Vec<usize>,
    items: Vec<T>,
}

impl<T> Default for Lists<T> {
    fn default() -> Self {
        Lists {
            start: vec![0],
            items: Vec::new(),
        }
    }
}

impl<T: Copy> Lists<T> {
    /// The number of lists (vertices).
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// Whether there are no lists.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Vertex `v`'s list (empty past the end).
    pub fn get(&self, v: usize) -> &[T] {
        match (self.start.get(v), self.start.get(v + 1)) {
            (Some(&a), Some(&b)) => &self.items[a..b],
            _ => &[],
        }
    }

    /// The number of items over all lists.
    pub fn item_count(&self) -> usize {
        self.items.len()
    }

    /// Appends one list.
    pub(crate) fn push(&mut self, items: impl IntoIterator<Item = T>) {
        self.items.extend(items);
        self.start.push(self.items.len());
    }

    /// Appends a copy of `from`'s list `s` for each `s` of `sources`, in that order.
    pub(crate) fn extend_gathered(
        &mut self,
        from: &Lists<T>,
        sources: impl IntoIterator<Item = usize>,
    ) {
        for s in sources {
            let list = from.get(s);
            self.items.extend_from_slice(list);
            self.start.push(self.items.len());
        }
    }
}
