//! `Color::Associate` with the way it found its index (for `inspect`).

use super::*;

impl AssociativePalette {
    /// [`associate`](Self::associate), also saying how the index was found.
    pub fn associate_explained<R: Real>(
        &mut self,
        color: &Color<R>,
        spread: i32,
        search: i32,
        sink: &mut impl PaletteSink,
    ) -> Association {
        let cell = self.cell_of(color);
        let [r0, g0, b0] = cell;
        let found = self.cell(r0, g0, b0);
        if found != 0 {
            return Association {
                index: found,
                cell,
                decision: Decision::Hit,
            };
        }
        if self.allocated == FULL {
            let (index, decision) = self.search_full(cell, search);
            return Association {
                index,
                cell,
                decision,
            };
        }
        let a = self.a as i64;
        // Allocate a new one: min(63,R/4) is a Col, passed as an int.
        let n = self.allocated as u8;
        let four = R::from_f64(4.0);
        let sixty_three = R::from_f64(63.0);
        let dac = [
            c_min(sixty_three, color.r / four).to_c_int(),
            c_min(sixty_three, color.g / four).to_c_int(),
            c_min(sixty_three, color.b / four).to_c_int(),
        ];
        sink.load_color(n, dac[0], dac[1], dac[2]);
        let activated = self.allocated % 10 == 1;
        if activated {
            sink.activate_palette();
        }
        let spread = spread as i64;
        let reach = |c0: usize| inclusive(c0 as i64, c_min(a, c0 as i64 + spread));
        let (rs, gs, bs) = (reach(r0), reach(g0), reach(b0));
        if !self.row_bits.is_empty() {
            // Row by row, the empty cells of the run are the bits of the
            // run not set yet: only they are written.
            let filled = bits_of(bs.clone());
            for r1 in rs {
                for g1 in gs.clone() {
                    let row = r1 * self.side + g1;
                    let mut empty = filled & !self.row_bits[row];
                    self.row_bits[row] |= filled;
                    while empty != 0 {
                        let b1 = empty.trailing_zeros() as usize;
                        empty &= empty - 1;
                        self.table[row * self.side + b1] = n;
                    }
                }
            }
        } else {
            for r1 in rs {
                for g1 in gs.clone() {
                    let row = (r1 * self.side + g1) * self.side;
                    for c in &mut self.table[row + bs.start..row + bs.end] {
                        if *c == 0 {
                            *c = n;
                        }
                    }
                }
            }
        }
        self.allocated += 1;
        Association {
            index: n,
            cell,
            decision: Decision::Allocated { dac, activated },
        }
    }
}
