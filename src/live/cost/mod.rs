//! How long RAY took on a 486: a cost model built from the operations each
//! row really performs, weighted with the 486's published cycle counts.
//!
//! # How the operations are counted
//!
//! The tracer ([`crate::ray::trace`]) is generic over its float type. [`Counted`]
//! is an `f32` that performs exactly the `f32` operation of each call (so a
//! [`World<Counted>`] traces the same bits as the faithful `World<f32>`; a
//! test checks every pixel of Figure 1) and counts it, by kind, in a
//! per-thread counter: additions and subtractions, multiplications,
//! divisions, square roots, `pow` calls, comparisons, negations, and
//! `int`/`float` conversions. The arithmetic of `trace.rs` is untouched;
//! only the instance of the generic code differs. [`RowMeter`] traces each
//! row a second time with `World<Counted>` to get the row's [`Work`]; the
//! bytes that reach the card always come from the faithful `World<f32>`.
//!
//! The palette's work is counted from the decisions of a shadow copy of the
//! associative palette fed the same colours ([`PaletteMeter`]): one table
//! lookup per pixel, the cells an allocation spreads into, the cells a
//! search visits once the palette is full, palette loads and activations
//! (768 `OUT`s to port 3C9h each), and the bytes written to video memory.
//!
//! # How the operations are weighted
//!
//! [`CostModel::I486DX_33`] uses the clock counts of Intel's *i486
//! Microprocessor Programmer's Reference Manual* (1990) for the on-chip
//! FPU: `FADD`/`FSUB` 8-20 (10 taken), `FMUL` 11 (m32real) to 16
//! (register; 14 taken), `FDIV` 73, `FSQRT` 83-87 (85), `FCOM` 4 plus
//! `FSTSW AX` 3, `SAHF` 2 and a conditional jump 3 (12 together), `FCHS` 6,
//! `FILD` 9-12 (10), `FISTP` 29-34 plus the control-word switch a 1994
//! compiler emits around it for C's truncating `(int)` (`FSTCW`/`FLDCW`
//! twice: about 45 together). `pow(x, 20.0)` of the runtime library goes
//! through `FYL2X` (196-329), `F2XM1` (140-279), `FSCALE` (30-32),
//! `FRNDINT` (21-30) and argument checks: 700 taken. Every `Vector` and
//! `Color` operator of the listing returns a new object, so each operand
//! passes through memory: an `FLD m32real` (3) and an `FSTP m32real` (7)
//! per arithmetic operation, 10 cycles.
//!
//! Integer work: about 260 cycles per pixel outside the FPU (the loop, the
//! call of `Scene::Ray`, the virtual `Intersect`/`GetNormal` calls and the
//! copies of `Vector` objects, 6 floats each; the associative table index
//! `(R0*(A+1)+G0)*(A+1)+B0` with two `IMUL`s at 13-26), 12 cycles per
//! table cell spread into or searched, 1 µs per ISA bus access to video
//! memory (one per 16-bit word written) and to the DAC port.
//!
//! **Calibration.** The article reports that Figure 1 takes one to three
//! minutes on a 486DX-33. With the published weights above and an
//! estimated integer overhead of 260 cycles per pixel, the model gives 84 s
//! for Figure 1 (35.7 M additions, 38.4 M multiplications, 6.3 M
//! divisions, 2.35 M square roots, 173 k `pow` calls, 8.1 M comparisons):
//! inside the reported range without any fitted factor. The integer
//! overhead is the least certain weight, but it is small (2.4 s of the
//! 84 s). A unit test keeps the estimate between 60 and 180 s.
//!
//! [`CostModel::I486SX_25`] has no FPU: every floating-point instruction
//! goes to the compiler's x87 emulator (an interrupt per instruction, then
//! the arithmetic in integer code). Its weights are **measured times of a
//! period emulator**, Borland's Turbo C emulator under MS-DOS, as
//! published by W. Metzenthen in the notes of his wm-FPU-emu (the Linux
//! kernel's `arch/x86/math-emu/README`, section "Performance of
//! wm-FPU-emu"): microseconds per operation on a 33 MHz 386 with 64 KiB
//! cache, load and store included: `+` 60.5, `-` 61.1-65.5, `*` 71.0, `/`
//! 61.2-75.0, `sqrt()` 128.7, `log()` 413.1-419.1, `exp()` 479.1. Times 33
//! MHz, they are cycles: addition 1997 (the table's `+`; the counter holds
//! subtractions too, up to 8% dearer), multiplication 2343, division 2247
//! (the middle of its range), square root 4247, and `pow(x, 20.0)`, computed
//! as `exp(20 log x)`, 31885 (`log` + `exp` + `*`). The operand traffic is
//! in these times (the weight `operand` is 0). Comparisons, negations and
//! conversions are not in the table; each is, like `+`, a load, one
//! instruction and a store or status read through the emulator, and is
//! taken at the cost of `+` (1997). The cycles are spent at 25 MHz.
//!
//! These are a 386's cycles: the 486 runs the same integer code in fewer
//! clocks (a register `ADD` or `MOV` takes 2 on the 386, 1 on the 486), so
//! the model is an upper bound. It gives Figure 1 about 2:23:00, the
//! article "up to an hour" (see the README's "The 486SX-25").

use std::cell::Cell;
use std::fmt;

use crate::ray::raytrace::RowSource;
use crate::ray::real::Real;
use crate::ray::trace::{Color, World};
use crate::scene::Scene;

mod clock;
mod counted;
mod palette_meter;
pub use clock::*;
pub use counted::*;
#[cfg(test)]
use palette_meter::search_visits;
pub use palette_meter::PaletteMeter;

/// The operations of a piece of a run (a row, a whole picture), by kind.
///
/// The field order is the order of the counters in a recording's cost
/// record ([`crate::live::record`]), and must not change within a format version.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Work {
    /// Pixels traced.
    pub pixels: u64,
    /// Floating-point additions and subtractions.
    pub add: u64,
    /// Floating-point multiplications.
    pub mul: u64,
    /// Floating-point divisions.
    pub div: u64,
    /// Square roots.
    pub sqrt: u64,
    /// `pow` calls (the specular exponent).
    pub pow: u64,
    /// Floating-point comparisons (each with its status-word test).
    pub cmp: u64,
    /// Negations.
    pub neg: u64,
    /// `float` to `int` conversions.
    pub to_int: u64,
    /// `int` to `float` conversions.
    pub from_int: u64,
    /// Associative palette cells written by a spread or read by a search.
    pub palette_cells: u64,
    /// `VESA_LoadColor` calls.
    pub palette_loads: u64,
    /// `VESA_ActivatePalette` calls made by the palette.
    pub activations: u64,
    /// Bytes written to video memory.
    pub vram_bytes: u64,
}

impl Work {
    /// The number of counters, as stored in a recording.
    pub const FIELDS: usize = 14;

    /// The counters in field order.
    pub fn to_array(&self) -> [u64; Self::FIELDS] {
        [
            self.pixels,
            self.add,
            self.mul,
            self.div,
            self.sqrt,
            self.pow,
            self.cmp,
            self.neg,
            self.to_int,
            self.from_int,
            self.palette_cells,
            self.palette_loads,
            self.activations,
            self.vram_bytes,
        ]
    }

    /// The counters from field order.
    pub fn from_array(a: [u64; Self::FIELDS]) -> Work {
        Work {
            pixels: a[0],
            add: a[1],
            mul: a[2],
            div: a[3],
            sqrt: a[4],
            pow: a[5],
            cmp: a[6],
            neg: a[7],
            to_int: a[8],
            from_int: a[9],
            palette_cells: a[10],
            palette_loads: a[11],
            activations: a[12],
            vram_bytes: a[13],
        }
    }

    /// The sum of two counts (saturating).
    pub fn plus(&self, other: &Work) -> Work {
        let (a, b) = (self.to_array(), other.to_array());
        let mut s = [0; Self::FIELDS];
        for i in 0..Self::FIELDS {
            s[i] = a[i].saturating_add(b[i]);
        }
        Work::from_array(s)
    }

    fn add_fpu(&mut self, c: [u64; OPS]) {
        self.add += c[Op::Add as usize];
        self.mul += c[Op::Mul as usize];
        self.div += c[Op::Div as usize];
        self.sqrt += c[Op::Sqrt as usize];
        self.pow += c[Op::Pow as usize];
        self.cmp += c[Op::Cmp as usize];
        self.neg += c[Op::Neg as usize];
        self.to_int += c[Op::ToInt as usize];
        self.from_int += c[Op::FromInt as usize];
    }
}

/// Clock counts of one machine for each kind of work (see the module
/// documentation for where they come from).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostModel {
    /// Name shown in the title bar, e.g. `486DX-33`.
    pub name: &'static str,
    /// Clock frequency in Hz.
    pub clock_hz: f64,
    /// Cycles per addition or subtraction.
    pub add: f64,
    /// Cycles per multiplication.
    pub mul: f64,
    /// Cycles per division.
    pub div: f64,
    /// Cycles per square root.
    pub sqrt: f64,
    /// Cycles per `pow` call.
    pub pow: f64,
    /// Cycles per comparison (compare, status word, branch).
    pub cmp: f64,
    /// Cycles per negation.
    pub neg: f64,
    /// Cycles per `float` to `int` conversion.
    pub to_int: f64,
    /// Cycles per `int` to `float` conversion.
    pub from_int: f64,
    /// Cycles of memory traffic per arithmetic operation (operand load,
    /// result store).
    pub operand: f64,
    /// Integer cycles per pixel (loop, calls, object copies, table index).
    pub pixel: f64,
    /// Cycles per palette cell spread into or searched.
    pub palette_cell: f64,
    /// Cycles per `VESA_LoadColor`.
    pub palette_load: f64,
    /// Seconds per ISA bus access (video memory word, DAC port).
    pub bus_access_s: f64,
}

impl CostModel {
    /// An Intel 486DX at 33 MHz with its on-chip FPU.
    pub const I486DX_33: CostModel = CostModel {
        name: "486DX-33",
        clock_hz: 33.0e6,
        add: 10.0,
        mul: 14.0,
        div: 73.0,
        sqrt: 85.0,
        pow: 700.0,
        cmp: 12.0,
        neg: 6.0,
        to_int: 45.0,
        from_int: 10.0,
        operand: 10.0,
        pixel: 260.0,
        palette_cell: 12.0,
        palette_load: 40.0,
        bus_access_s: 1.0e-6,
    };

    /// An Intel 486SX at 25 MHz: no FPU, floating point through Borland's
    /// emulator, at its measured times (module documentation).
    pub const I486SX_25: CostModel = CostModel {
        name: "486SX-25",
        clock_hz: 25.0e6,
        add: 1997.0,
        mul: 2343.0,
        div: 2247.0,
        sqrt: 4247.0,
        pow: 31885.0,
        cmp: 1997.0,
        neg: 1997.0,
        to_int: 1997.0,
        from_int: 1997.0,
        operand: 0.0,
        pixel: 260.0,
        palette_cell: 12.0,
        palette_load: 40.0,
        bus_access_s: 1.0e-6,
    };

    /// Clock cycles of `w` (bus time excluded).
    pub fn cycles(&self, w: &Work) -> f64 {
        let f = |n: u64| n as f64;
        let arithmetic = w.add + w.mul + w.div + w.sqrt + w.neg;
        f(w.add) * self.add
            + f(w.mul) * self.mul
            + f(w.div) * self.div
            + f(w.sqrt) * self.sqrt
            + f(w.pow) * self.pow
            + f(w.cmp) * self.cmp
            + f(w.neg) * self.neg
            + f(w.to_int) * self.to_int
            + f(w.from_int) * self.from_int
            + f(arithmetic) * self.operand
            + f(w.pixels) * self.pixel
            + f(w.palette_cells) * self.palette_cell
            + f(w.palette_loads) * self.palette_load
    }

    /// Seconds `w` takes on this machine: cycles over the clock, plus the
    /// ISA bus accesses (one per 16-bit word of video memory, 768 per
    /// palette activation).
    pub fn seconds(&self, w: &Work) -> f64 {
        let bus = w.vram_bytes.div_ceil(2) + w.activations * 768;
        self.cycles(w) / self.clock_hz + bus as f64 * self.bus_access_s
    }
}

/// Where the work of the row being written waits for the screen
/// wrappers (recorder, pacer) that need it: set by the row source, read
/// when the row reaches the screen.
pub type WorkSlot = std::rc::Rc<Cell<Option<Work>>>;

/// Measures the [`Work`] of each row: traces it with a `World<Counted>`
/// and runs the palette meter on the colours.
#[derive(Debug, Clone)]
pub struct RowMeter {
    world: World<Counted>,
    palette: PaletteMeter,
    colors: Vec<Color<Counted>>,
    bw: bool,
}

impl RowMeter {
    /// A meter for `scene` (its render settings included).
    pub fn new(scene: &Scene) -> RowMeter {
        RowMeter {
            world: scene.world(),
            palette: PaletteMeter::new(&scene.render),
            colors: Vec::new(),
            bw: scene.render.bw,
        }
    }

    /// The work of row `z` (`width` pixels), rows taken in RAY's order.
    pub fn row(&mut self, z: i32, width: usize) -> Work {
        self.colors.resize(width, Color::default());
        take_counts();
        for (x, c) in self.colors.iter_mut().enumerate() {
            *c = self.world.pixel(x as i32, z);
        }
        let mut w = Work {
            pixels: width as u64,
            vram_bytes: width as u64,
            ..Work::default()
        };
        if self.bw {
            // GrayScale: three products and two sums in double, one
            // conversion to int per pixel.
            COUNTS.with(|c| {
                let n = width as u64;
                c[Op::Mul as usize].set(c[Op::Mul as usize].get() + 3 * n);
                c[Op::Add as usize].set(c[Op::Add as usize].get() + 2 * n);
                c[Op::Cmp as usize].set(c[Op::Cmp as usize].get() + n);
                c[Op::ToInt as usize].set(c[Op::ToInt as usize].get() + n);
            });
        } else {
            self.palette.row(&self.colors, &mut w);
        }
        w.add_fpu(take_counts());
        w
    }

    /// The traced colours of the last row measured (the same bits as the
    /// faithful tracer's).
    pub fn colors(&self) -> impl Iterator<Item = Color<f32>> + '_ {
        self.colors.iter().map(|c| Color::new(c.r.0, c.g.0, c.b.0))
    }
}

/// The work of a whole picture.
pub fn picture_work(scene: &Scene) -> Work {
    let (w, h) = scene.render.resolution();
    let mut meter = RowMeter::new(scene);
    (1..=h as i32).rev().fold(Work::default(), |acc, z| {
        acc.plus(&meter.row(z, w as usize))
    })
}

/// A first estimate of the work of the whole of `scene`, quick on large
/// scenes: every `every`-th row is measured (the palette meter seeing only
/// those rows), and each counter scaled up to all rows. Exact when `every`
/// is 1.
pub fn sampled_picture_work(scene: &Scene, every: u32) -> Work {
    let (w, h) = scene.render.resolution();
    let every = every.max(1) as usize;
    let mut meter = RowMeter::new(scene);
    let rows: Vec<i32> = (1..=h as i32).rev().step_by(every).collect();
    let sampled = rows.iter().fold(Work::default(), |acc, &z| {
        acc.plus(&meter.row(z, w as usize))
    });
    let (all, seen) = (u64::from(h), rows.len().max(1) as u64);
    Work::from_array(sampled.to_array().map(|n| n.saturating_mul(all) / seen))
}

/// The tracing load above which [`quick_picture_work`] counts only some
/// rows: pixels times objects (the plain tracer tests every object for
/// every ray; counting that took about 6 ns per pixel and object, 1.9 s
/// of CPU for `scenes/many-1024.toml`, on the development machine).
pub const EXACT_COUNT_LOAD: u64 = 32 << 20;

/// How many rows [`quick_picture_work`] takes for each row it counts:
/// 1 (every row, exact) while pixels times objects stays within
/// [`EXACT_COUNT_LOAD`].
pub fn rows_per_counted_row(scene: &Scene) -> u32 {
    let (w, h) = scene.render.resolution();
    let load = u64::from(w) * u64::from(h) * (scene.objects.len().max(1) as u64);
    let every = load
        .div_ceil(EXACT_COUNT_LOAD)
        .clamp(1, u64::from(h.max(1)));
    every as u32
}

/// The work of a whole picture as `render --json` reports it, quick on
/// large scenes: with `every` 1 it is [`picture_work`]; otherwise the
/// floating-point operations of every `every`-th row are counted and
/// scaled up to all rows, while everything else (pixels, video memory,
/// and the palette meter, fed the colours of every row from the fast
/// path, which are the faithful bits) is exact. Returns the work and the
/// number of rows whose operations were counted.
pub fn quick_picture_work(scene: &Scene, every: u32) -> (Work, u32) {
    let (w, h) = scene.render.resolution();
    if every <= 1 {
        return (picture_work(scene), u32::from(h));
    }
    let (w, every) = (w as usize, every as usize);
    let world: World<f32> = scene.world();
    let fast = crate::paths::fast::FastTracer::<f32, crate::paths::fast::Listing>::new(&world)
        .for_image(w, usize::from(h));
    let counted_world: World<Counted> = scene.world();
    let mut palette = PaletteMeter::new(&scene.render);
    let mut colors = vec![Color::<f32>::default(); w];
    let mut total = Work {
        pixels: w as u64 * u64::from(h),
        vram_bytes: w as u64 * u64::from(h),
        ..Work::default()
    };
    let mut fpu = Work::default();
    let mut counted = 0u32;
    take_counts();
    for (k, z) in (1..=h as i32).rev().enumerate() {
        if k % every == 0 {
            for x in 0..w {
                std::hint::black_box(counted_world.pixel(x as i32, z));
            }
            fpu.add_fpu(take_counts());
            counted += 1;
        }
        if !scene.render.bw {
            fast.row_into(z, &mut colors);
            palette.row(&colors, &mut total);
        }
    }
    let (all, seen) = (u64::from(h), u64::from(counted.max(1)));
    let mut fpu = Work::from_array(fpu.to_array().map(|n| n.saturating_mul(all) / seen));
    if scene.render.bw {
        // GrayScale's operations (see [`RowMeter::row`]), for every pixel.
        let n = total.pixels;
        fpu.mul += 3 * n;
        fpu.add += 2 * n;
        fpu.cmp += n;
        fpu.to_int += n;
    }
    let total = total.plus(&fpu);
    (total, counted)
}

/// A [`RowSource`] that gives the faithful `f32` rows of `world` and, for
/// each row, hands its measured [`Work`] to `sink` before returning.
///
/// The rows are traced once, by the meter's `World<Counted>`, whose
/// colours are the faithful tracer's bits ([`Counted`] performs each
/// `f32` operation itself); builds with debug assertions trace each row
/// with `world` as well and check that every bit agrees.
pub struct MeteredRows<'a, F> {
    world: &'a World<f32>,
    meter: RowMeter,
    sink: F,
}

impl<'a, F: FnMut(Work)> MeteredRows<'a, F> {
    /// Rows of `world` (built from `scene`), metered.
    pub fn new(scene: &Scene, world: &'a World<f32>, sink: F) -> Self {
        MeteredRows {
            world,
            meter: RowMeter::new(scene),
            sink,
        }
    }
}

impl<F: FnMut(Work)> RowSource<f32> for MeteredRows<'_, F> {
    fn row(&mut self, z: i32, out: &mut [Color<f32>]) {
        let work = self.meter.row(z, out.len());
        for (o, c) in out.iter_mut().zip(self.meter.colors()) {
            *o = c;
        }
        if cfg!(debug_assertions) {
            let mut faithful = vec![Color::default(); out.len()];
            let mut world = self.world;
            world.row(z, &mut faithful);
            let bits = |c: &Color<f32>| [c.r, c.g, c.b].map(f32::to_bits);
            assert!(
                faithful.iter().map(bits).eq(out.iter().map(bits)),
                "row {z}: the counted colours differ from the faithful ones"
            );
        }
        (self.sink)(work);
    }
}

#[cfg(test)]
mod tests;
