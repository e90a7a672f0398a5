//! Tests of `palette`.

use super::*;

#[derive(Default)]
struct Log(Vec<String>);
impl PaletteSink for Log {
    fn load_color(&mut self, i: u8, r: i32, g: i32, b: i32) {
        self.0.push(format!("load {i} {r} {g} {b}"));
    }
    fn activate_palette(&mut self) {
        self.0.push("activate".into());
    }
}

fn c(r: f32, g: f32, b: f32) -> Color<f32> {
    Color::new(r, g, b)
}

/// `look_up` gives each cell's index, and 0 for an offset outside the
/// table, whether the or of the offsets bounds them inside the table
/// (`A` = 63: 64³ cells, gathered eight at a time where AVX2 is) or
/// not (`A` = 62, or an offset outside), in tables of 8 and 64 cells
/// too, and fills only as many bytes as there are cells (1003: a
/// tail); the table starts zero.
#[test]
fn look_up_gives_the_cells_with_and_without_the_bound() {
    for (a, a0) in [(63usize, 10), (62, 10), (1, 0), (3, 0)] {
        let mut p = AssociativePalette::new(a, a0).unwrap();
        let len = p.table.len();
        assert!(p.table.iter().all(|&b| b == 0));
        for (k, cell) in p.table.iter_mut().enumerate() {
            *cell = (k % 251) as u8;
        }
        let inside: Vec<u32> = (0..1003u32).map(|k| (k * 7919) % len as u32).collect();
        let mut outside = inside.clone();
        outside[500] = len as u32;
        outside[501] = u32::MAX;
        for cells in [&inside, &outside] {
            let mut out = vec![0xAAu8; cells.len() + 3];
            p.look_up(cells, &mut out);
            for (k, &at) in cells.iter().enumerate() {
                let want = p.table.get(at as usize).copied().unwrap_or(0);
                assert_eq!(out[k], want, "A {a}, cell {k} at {at}");
            }
            assert_eq!(&out[cells.len()..], &[0xAA; 3]);
        }
    }
}

/// The memo of [`AssociativePalette::associate`] for a full palette
/// gives what the port (`associate_explained`) gives, colour after
/// colour, for several `Search` values.
#[test]
fn full_palette_memo_matches_the_port() {
    let mut fast = AssociativePalette::new(63, 10).unwrap();
    let mut port = fast.clone();
    let (mut lf, mut lp) = (Log::default(), Log::default());
    let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    let (mut approximate, mut black) = (0, 0);
    for k in 0..60_000 {
        let col = c(next() * 300.0 - 20.0, next() * 280.0, next() * 256.0);
        let search = [3, 3, 0, 7][(k / 15_000) % 4];
        let spread = 2;
        let a = fast.associate(&col, spread, search, &mut lf);
        let b = port.associate_explained(&col, spread, search, &mut lp);
        match b.decision {
            Decision::Approximate { .. } => approximate += 1,
            Decision::Black => black += 1,
            _ => {}
        }
        assert_eq!(a, b.index, "colour {k}");
    }
    assert!(approximate > 1000 && black > 1000, "{approximate} {black}");
    assert_eq!(fast.allocated(), FULL);
    assert_eq!(lf.0, lp.0);
    assert_eq!(fast.table, port.table);
}

/// RAYOBJ.CPP's full-palette search, cell by cell over the table (the
/// C loops, nothing kept): what a full palette must answer for an
/// empty cell.
fn naive_search(p: &AssociativePalette, [r0, g0, b0]: [usize; 3], search: i32) -> u8 {
    let (a, s) = (p.a as i64, search as i64);
    let (r0, g0, b0) = (r0 as i64, g0 as i64, b0 as i64);
    let cell = |r: i64, g: i64, b: i64| p.cell(r as usize, g as usize, b as usize);
    for r1 in r0..=a.min(r0 + s) {
        for g1 in g0..=a.min(g0 + s) {
            for b1 in b0..=a.min(b0 + s) {
                if cell(r1, g1, b1) != 0 {
                    return cell(r1, g1, b1);
                }
            }
        }
    }
    for r1 in 0.max(r0 - s)..=r0 {
        for g1 in 0.max(g0 - s)..=g0 {
            for b1 in 0.max(b0 - s)..=b0 {
                if cell(r1, g1, b1) != 0 {
                    return cell(r1, g1, b1);
                }
            }
        }
    }
    0
}

/// A palette of size `a`, `a0` filled up with random colours (spread
/// `spread`), the colours drawn by `next`.
fn filled(a: usize, a0: usize, spread: i32, next: &mut impl FnMut() -> f32) -> AssociativePalette {
    let mut p = AssociativePalette::new(a, a0).unwrap();
    let mut log = Log::default();
    while !p.is_full() {
        let col = c(next() * 256.0, next() * 256.0, next() * 256.0);
        p.associate(&col, spread, 3, &mut log);
    }
    p
}

/// The table is the one RAYOBJ.CPP's spread loop makes, and the row
/// bits kept along with it say which cells hold an index, cell by
/// cell, at every step of filling tables of 64 cells a row and fewer
/// (written through the bits) and of 101 (by the loop, without bits).
#[test]
fn row_bits_follow_the_table() {
    let mut rng = crate::test_rng::XorShift(0x51_7cc1_b727_220a);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    for (a, a0, spread) in [
        (63usize, 10, 7),
        (63, 0, 0),
        (40, 5, 2),
        (1, 0, 1),
        (62, 3, 63),
    ] {
        let mut p = AssociativePalette::new(a, a0).unwrap();
        let mut log = Log::default();
        let side = a + 1;
        // (Small tables, or wide spreads, fill before the palette.)
        let mut reference = p.table.clone();
        for _ in 0..600 {
            let col = c(next() * 300.0, next() * 256.0, next() * 256.0);
            let got = p.associate_explained(&col, spread, 3, &mut log);
            if let Decision::Allocated { .. } = got.decision {
                // RAYOBJ.CPP's spread loop, cell by cell.
                let reach = |c0: usize| c0..=(c0 + spread as usize).min(a);
                let [r0, g0, b0] = got.cell;
                for r1 in reach(r0) {
                    for g1 in reach(g0) {
                        for b1 in reach(b0) {
                            let at = (r1 * side + g1) * side + b1;
                            if reference[at] == 0 {
                                reference[at] = got.index;
                            }
                        }
                    }
                }
            }
            assert_eq!(p.table, reference, "A {a}, spread {spread}");
            for row in 0..p.row_bits.len() {
                for b in 0..side {
                    let set = p.row_bits[row] >> b & 1 == 1;
                    assert_eq!(set, p.table[row * side + b] != 0, "A {a}, row {row}, B {b}");
                }
                assert_eq!(p.row_bits[row] >> side.min(63) >> (side / 64), 0);
            }
        }
    }
    assert!(AssociativePalette::new(64, 0).unwrap().row_bits.is_empty());
}

/// A full palette answers every empty cell as the C loops do: through
/// `associate` (kept answers) and `answer_full` (a row of cells at a
/// time), for tables with row bits (`A` <= 63) and without, and for
/// `Search` 0, 3, 7 and wider than the table; an offset outside the
/// table is left at 0 and said so.
#[test]
fn full_palette_answers_are_the_c_search() {
    let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    let mut log = Log::default();
    let (mut found, mut black) = (0, 0);
    for (a, a0, spread) in [(63usize, 10, 2), (63, 0, 0), (20, 3, 1), (100, 10, 3)] {
        let indexer = CellIndexer::new(a, a0);
        for search in [3, 0, 7, 300] {
            let mut p = filled(a, a0, spread, &mut next);
            let mut q = p.clone();
            for _ in 0..40 {
                let colors: Vec<Color<f32>> = (0..203)
                    .map(|_| c(next() * 300.0, next() * 270.0, next() * 256.0))
                    .collect();
                let mut k = [[0i32; 203]; 3];
                for (i, col) in colors.iter().enumerate() {
                    k[0][i] = col.r as i32;
                    k[1][i] = col.g as i32;
                    k[2][i] = col.b as i32;
                }
                let cells = indexer.offsets(&k);
                let mut out = vec![0u8; 203];
                p.look_up(&cells, &mut out);
                assert!(p.answer_full(&cells, search, &mut out));
                for (i, col) in colors.iter().enumerate() {
                    let cell = p.cell_of(col);
                    let want = match p.cell(cell[0], cell[1], cell[2]) {
                        0 => naive_search(&p, cell, search),
                        hit => hit,
                    };
                    match want {
                        0 => black += 1,
                        _ => found += 1,
                    }
                    assert_eq!(out[i], want, "A {a}, Search {search}, pixel {i}");
                    assert_eq!(q.associate(col, spread, search, &mut log), want);
                }
            }
            let mut cells = vec![0u32, p.table.len() as u32, 7];
            cells[0] = indexer.offsets(&[[0], [0], [0]])[0];
            let mut out = vec![0u8; 3];
            p.look_up(&cells, &mut out);
            assert!(!p.answer_full(&cells, search, &mut out));
            assert_eq!(out[1], 0);
        }
    }
    assert!(found > 10_000 && black > 1_000, "{found} {black}");
    // Not full: nothing done.
    let mut p = AssociativePalette::new(63, 10).unwrap();
    let mut out = [0u8; 2];
    assert!(!p.answer_full(&[0, 1], 3, &mut out));
}

/// `answer_full` over runs of pixels of one cell (answered once per
/// run), with offsets outside the table among them (left at 0, and
/// said so), gives each pixel what the C loops give.
#[test]
fn answer_full_of_runs_of_one_cell() {
    let mut rng = crate::test_rng::XorShift(0x4f6c_dd1d_9e37_79b9);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    let indexer = CellIndexer::new(63, 10);
    let mut p = filled(63, 10, 2, &mut next);
    for round in 0..30 {
        let (mut cells, mut want) = (Vec::new(), Vec::new());
        let mut outside = false;
        while cells.len() < 200 + round {
            let col = c(next() * 300.0, next() * 270.0, next() * 256.0);
            let k = [[col.r as i32], [col.g as i32], [col.b as i32]];
            let (at, answer) = if next() < 0.05 {
                outside = true;
                (p.table.len() as u32 + (next() * 100.0) as u32, 0)
            } else {
                let cell = p.cell_of(&col);
                let answer = match p.cell(cell[0], cell[1], cell[2]) {
                    0 => naive_search(&p, cell, 3),
                    hit => hit,
                };
                (indexer.offsets(&k)[0], answer)
            };
            for _ in 0..1 + (next() * 6.0) as usize {
                cells.push(at);
                want.push(answer);
            }
        }
        let mut out = vec![0u8; cells.len()];
        p.look_up(&cells, &mut out);
        assert_eq!(p.answer_full(&cells, 3, &mut out), !outside);
        assert_eq!(out, want, "round {round}");
    }
}

/// The search in plain integer steps gives, for every empty cell of
/// full tables of several sizes (sides a power of two and not, with
/// row bits and without), what the C loops give, for `Search` 0 to 7,
/// 40, 63, wider than the table and negative.
#[test]
fn search_rows_is_the_c_search() {
    let mut rng = crate::test_rng::XorShift(0x7f4a_7c15_2545_f491);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    // And a side of 71 (no row bits), a negative `Search`.
    let tables = [&SEARCH_TABLES[..], &[(70, 5, 2)]].concat();
    let searches = [&SEARCHES[..], &[-1]].concat();
    let prepare = |_: &mut AssociativePalette, _: i32| {};
    let search = |p: &AssociativePalette, at: usize, search: i32| p.search_rows(at, search);
    assert_searches_are_the_c_search(&tables, &searches, &mut next, prepare, search);
}

/// The full tables the searches are checked on: `filled(a, a0,
/// spread)` with sides a power of two and not.
const SEARCH_TABLES: [(usize, usize, i32); 5] =
    [(63, 10, 2), (63, 0, 1), (20, 3, 1), (7, 0, 0), (47, 5, 0)];

/// The `Search` values they are checked for: 0 to 7, 40, 63 and wider
/// than any table.
const SEARCHES: [i32; 11] = [0, 1, 2, 3, 4, 5, 6, 7, 40, 63, 300];

/// For every empty cell of full tables `filled(a, a0, spread)` (every
/// 37th for a `Search` over 7: the C loops are slow), `search` after
/// `prepare` gives what the C loops give; enough cells find a colour
/// and enough find none.
fn assert_searches_are_the_c_search(
    tables: &[(usize, usize, i32)],
    searches: &[i32],
    next: &mut impl FnMut() -> f32,
    prepare: impl Fn(&mut AssociativePalette, i32),
    search: impl Fn(&AssociativePalette, usize, i32) -> u8,
) {
    let (mut found, mut black) = (0, 0);
    for &(a, a0, spread) in tables {
        for &s in searches {
            let mut p = filled(a, a0, spread, &mut *next);
            prepare(&mut p, s);
            let side = a + 1;
            let step = if s > 7 { 37 } else { 1 };
            for at in (0..p.table.len()).step_by(step) {
                if p.table[at] != 0 {
                    continue;
                }
                let cell = [at / (side * side), at / side % side, at % side];
                let want = naive_search(&p, cell, s);
                match want {
                    0 => black += 1,
                    _ => found += 1,
                }
                assert_eq!(search(&p, at, s), want, "A {a}, Search {s}, cell {cell:?}");
            }
        }
    }
    assert!(found > 10_000 && black > 1_000, "{found} {black}");
}

/// The search by plane gives, for every empty cell of full tables
/// with row bits, what the C loops give, for `Search` 0 to 7, 40, 63
/// and wider than the table; and a full palette makes the masks after
/// [`PLANES_AFTER`] searches and answers through them as the C loops.
#[test]
fn search_planes_is_the_c_search() {
    let mut rng = crate::test_rng::XorShift(0x2545_f491_7f4a_7c15);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    let prepare = |p: &mut AssociativePalette, search: i32| {
        p.planes = PlaneMasks::new(&p.row_bits, p.side, search);
    };
    let search = |p: &AssociativePalette, at: usize, search: i32| p.search_planes(at, search);
    assert_searches_are_the_c_search(&SEARCH_TABLES, &SEARCHES, &mut next, prepare, search);
    // Through `associate`: rows first, then planes.
    let mut p = filled(63, 10, 2, &mut next);
    let mut log = Log::default();
    let mut empty = 0;
    for at in 0..p.table.len() {
        if p.table[at] != 0 {
            continue;
        }
        empty += 1;
        let side = p.side;
        let cell = [at / (side * side), at / side % side, at % side];
        let want = naive_search(&p, cell, 3);
        // A colour of the cell (A0 = 10 clamps the low cells).
        let col = c(
            (cell[0] * 4) as f32,
            (cell[1] * 4) as f32,
            (cell[2] * 4) as f32,
        );
        if p.cell_of(&col) != cell {
            continue;
        }
        assert_eq!(p.associate(&col, 2, 3, &mut log), want, "cell {cell:?}");
    }
    assert!(empty > 2 * PLANES_AFTER as usize && !p.planes.is_empty());
}

/// `transpose64` moves bit `j` of word `i` to bit `i` of word `j`.
#[test]
fn transpose64_transposes() {
    let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
    for _ in 0..50 {
        let m: [u64; 64] = std::array::from_fn(|_| rng.next_u64() & rng.next_u64());
        let mut t = m;
        transpose64(&mut t);
        for (i, row) in m.iter().enumerate() {
            for (j, column) in t.iter().enumerate() {
                assert_eq!(row >> j & 1, column >> i & 1, "{i} {j}");
            }
        }
    }
}

/// `smear` ors the `s+1` shifts `0 ..= s` of a word.
#[test]
fn smear_ors_the_shifts() {
    let mut rng = crate::test_rng::XorShift(0x51_7cc1_b727_220a);
    for _ in 0..200 {
        let x = rng.next_u64() & rng.next_u64() & rng.next_u64();
        for s in 0..64u32 {
            let (mut up, mut low) = (0u64, 0u64);
            for k in 0..=s {
                up |= x >> k;
                low |= x << k;
            }
            assert_eq!(smear(x, s, |y, k| y >> k), up, "{x:x} {s}");
            assert_eq!(smear(x, s, |y, k| y << k), low, "{x:x} {s}");
        }
    }
}

/// `zero_bytes` marks exactly the zero bytes of a word.
#[test]
fn zero_bytes_marks_the_zero_bytes() {
    let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
    let mut words: Vec<u64> = (0..20_000).map(|_| rng.next_u64()).collect();
    for b in 0..=255u64 {
        for at in 0..8 {
            words.push(b << (8 * at));
            words.push(!(0xFF << (8 * at)) | b << (8 * at));
        }
    }
    for (k, &w) in words.iter().enumerate() {
        let w = if k % 3 == 0 {
            w & 0x00FF_00FF_FF00_80FF
        } else {
            w
        };
        let want = (0..8).fold(0u64, |m, i| match w >> (8 * i) & 0xFF {
            0 => m | 0x80 << (8 * i),
            _ => m,
        });
        assert_eq!(zero_bytes(w), want, "{w:#x}");
    }
}

/// The full palette's memo holds the table rows it has answers for,
/// not a copy of the whole table (it was `side³` bytes, all written).
#[test]
fn full_palette_memo_holds_only_rows_with_answers() {
    let mut p = AssociativePalette::new(63, 10).unwrap();
    let mut log = Log::default();
    let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
    let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
    while p.allocated() != FULL {
        p.associate(
            &c(next() * 256.0, next() * 256.0, next() * 256.0),
            2,
            3,
            &mut log,
        );
    }
    // Dark reds only: a few rows of the table.
    for _ in 0..5_000 {
        p.associate(
            &c(next() * 40.0, next() * 8.0, next() * 256.0),
            2,
            3,
            &mut log,
        );
    }
    assert!(!p.memo.is_empty());
    assert!(p.memo.held() > 0);
    assert!(
        p.memo.held() <= 16 * p.side,
        "{} bytes held for a table of {}",
        p.memo.held(),
        p.table.len()
    );
}

#[test]
fn first_colour_allocates_index_one_and_activates() {
    let mut p = AssociativePalette::new(63, 10).unwrap();
    let mut log = Log::default();
    assert_eq!(p.associate(&c(40.0, 40.0, 40.0), 7, 3, &mut log), 1);
    assert_eq!(log.0, vec!["load 1 10 10 10", "activate"]);
    assert_eq!(p.allocated(), 2);
    // The cell is (10,10,10): below A0, clamped to A0.
    assert_eq!(p.cell_of(&c(0.0, 0.0, 0.0)), [10, 10, 10]);
    assert_eq!(p.associate(&c(0.0, 0.0, 0.0), 7, 3, &mut log), 1);
}

#[test]
fn spread_grows_only_upwards() {
    let mut p = AssociativePalette::new(63, 0).unwrap();
    let mut log = Log::default();
    p.associate(&c(80.0, 80.0, 80.0), 2, 1, &mut log); // cell 20
    assert_eq!(p.cell(20, 20, 20), 1);
    assert_eq!(p.cell(22, 22, 22), 1);
    assert_eq!(p.cell(23, 22, 22), 0);
    assert_eq!(p.cell(19, 20, 20), 0);
}

#[test]
fn activation_every_tenth_allocation() {
    let mut p = AssociativePalette::new(63, 0).unwrap();
    let mut log = Log::default();
    for k in 0..12 {
        p.associate(&c(k as f32 * 20.0, 0.0, 0.0), 0, 1, &mut log);
    }
    let activations = log.0.iter().filter(|l| *l == "activate").count();
    assert_eq!(activations, 2); // after entries 1 and 11
}

#[test]
fn full_palette_searches_then_goes_black() {
    let mut p = AssociativePalette::new(63, 0).unwrap();
    let mut log = Log::default();
    let mut k = 0;
    while p.allocated() < 255 {
        let (r, g) = (k % 64, k / 64);
        p.associate(&c(r as f32 * 4.0, g as f32 * 4.0, 0.0), 0, 1, &mut log);
        k += 1;
    }
    assert_eq!(p.allocated(), 255);
    // A colour whose cell is empty but whose neighbour below is set.
    let a = p.associate_explained(&c(4.0, 4.0, 4.0), 0, 1, &mut log);
    assert_eq!(a.decision, Decision::Approximate { cell: [0, 0, 0] });
    assert_eq!(a.index, 1);
    // Far away from every allocated cell: black.
    let a = p.associate_explained(&c(250.0, 250.0, 250.0), 0, 1, &mut log);
    assert_eq!((a.index, a.decision), (0, Decision::Black));
    assert_eq!(p.allocated(), 255);
}

#[test]
fn dac_value_is_quarter_in_float_truncated() {
    let mut p = AssociativePalette::new(63, 10).unwrap();
    let mut log = Log::default();
    p.associate(&c(255.9, 300.0, 47.99), 0, 1, &mut log);
    assert_eq!(log.0[0], "load 1 63 63 11");
}

#[test]
fn bad_configuration_is_an_error() {
    assert!(AssociativePalette::new(0, 0).is_err());
    assert!(AssociativePalette::new(256, 0).is_err());
    assert!(AssociativePalette::new(31, 32).is_err());
    assert!(AssociativePalette::new(31, 31).is_ok());
}
