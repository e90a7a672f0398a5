//! [`CellLists`]: a list of indices per cell, stored flat (the candidate
//! lists of [`super::tiles::Tiles`] and [`super::pencil::Pencil`]).

/// For each of a fixed number of cells, a list of indices, in the order
/// they were added.
#[derive(Debug, Clone, Default)]
pub struct CellLists {
    /// Cell `c` holds `items[start[c] .. start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl CellLists {
    /// Lists over `cells` cells: `add(push)` must call `push(cell, index)`
    /// for every entry, the same calls each time it is run (it is run
    /// twice: to count, then to fill).
    pub fn new(cells: usize, add: impl Fn(&mut dyn FnMut(usize, u32))) -> CellLists {
        let mut start = vec![0u32; cells + 1];
        add(&mut |c, _| start[c + 1] += 1);
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[cells] as usize];
        add(&mut |c, i| {
            items[fill[c] as usize] = i;
            fill[c] += 1;
        });
        CellLists { start, items }
    }

    /// The list of cell `c`.
    #[inline]
    pub fn get(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Number of entries over all cells.
    pub fn entries(&self) -> usize {
        self.items.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_land_in_their_cells_in_order() {
        let lists = CellLists::new(4, |push| {
            for (c, i) in [(2, 7), (0, 1), (2, 3), (3, 9), (2, 5)] {
                push(c, i);
            }
        });
        assert_eq!(lists.get(0), &[1]);
        assert!(lists.get(1).is_empty());
        assert_eq!(lists.get(2), &[7, 3, 5]);
        assert_eq!(lists.get(3), &[9]);
        assert_eq!(lists.entries(), 5);
    }
}
