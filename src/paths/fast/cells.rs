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

    /// Lists over `cells` cells whose lengths are known beforehand:
    /// `count(lengths)` sets `lengths[c]` to the length of list `c` (the
    /// slice starts zeroed), then `fill` pushes the entries
    /// ([`CellFill::push`]), in order. One pass over the entries instead
    /// of [`CellLists::new`]'s two, each push without a call through a
    /// pointer. `None` when the pushes do not match the lengths.
    pub fn with_lengths(
        cells: usize,
        count: impl FnOnce(&mut [u32]),
        fill: impl FnOnce(&mut CellFill),
    ) -> Option<CellLists> {
        let mut start = vec![0u32; cells + 1];
        count(&mut start[1..]);
        let mut total = 0u32;
        for s in &mut start[1..] {
            total = total.checked_add(*s)?;
            *s = total;
        }
        let mut filling = CellFill {
            next: start[..cells].to_vec(),
            items: vec![0u32; total as usize],
            overflow: false,
        };
        fill(&mut filling);
        let CellFill {
            next,
            items,
            overflow,
        } = filling;
        (!overflow && next[..] == start[1..]).then_some(CellLists { start, items })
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

    /// The length of the longest list (0 without cells).
    pub fn longest(&self) -> usize {
        self.start
            .windows(2)
            .map(|w| w[1].saturating_sub(w[0]))
            .max()
            .unwrap_or(0) as usize
    }

    /// Number of entries over all cells.
    pub fn entries(&self) -> usize {
        self.items.len()
    }
}

/// The lists of [`CellLists::with_lengths`] being filled.
#[derive(Debug)]
pub struct CellFill {
    /// Where the next entry of each cell goes.
    next: Vec<u32>,
    items: Vec<u32>,
    /// Set by a push past the end of the entries.
    overflow: bool,
}

impl CellFill {
    /// Appends `index` to the list of cell `c`.
    #[inline]
    pub fn push(&mut self, c: usize, index: u32) {
        match self.next.get_mut(c) {
            Some(at) if (*at as usize) < self.items.len() => {
                self.items[*at as usize] = index;
                *at += 1;
            }
            _ => self.overflow = true,
        }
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

    #[test]
    fn lists_with_lengths_are_the_lists_of_new() {
        let entries = [(2, 7), (0, 1), (2, 3), (3, 9), (2, 5)];
        let add = |push: &mut dyn FnMut(usize, u32)| {
            for (c, i) in entries {
                push(c, i);
            }
        };
        let count = |lengths: &mut [u32]| add(&mut |c, _| lengths[c] += 1);
        let fill = |f: &mut CellFill| add(&mut |c, i| f.push(c, i));
        let lists = CellLists::with_lengths(5, count, fill).unwrap();
        let old = CellLists::new(5, add);
        assert_eq!((&lists.start, &lists.items), (&old.start, &old.items));
        assert_eq!(lists.longest(), 3);
        assert_eq!(CellLists::new(0, |_| {}).longest(), 0);
        // Pushes that do not match the lengths give no lists.
        let short = |lengths: &mut [u32]| lengths[2] = 2;
        assert!(CellLists::with_lengths(5, short, fill).is_none());
        let long = |lengths: &mut [u32]| {
            count(lengths);
            lengths[1] += 1;
        };
        assert!(CellLists::with_lengths(5, long, fill).is_none());
        let shifted = |lengths: &mut [u32]| {
            count(lengths);
            lengths[0] += 1;
            lengths[2] -= 1;
        };
        assert!(CellLists::with_lengths(5, shifted, fill).is_none());
    }
}
