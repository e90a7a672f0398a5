//! Tests of `rows`.

use super::*;

/// A source whose pixel says where it is.
struct Coords;
impl Tracer<f32> for Coords {
    fn pixel(&self, x: i32, z: i32) -> Color<f32> {
        Color::new(x as f32, z as f32, (x * 7 + z) as f32)
    }
}

fn expected(width: usize, z: i32) -> Vec<Color<f32>> {
    (0..width).map(|x| Coords.pixel(x as i32, z)).collect()
}

/// Every row comes out as traced on the spot, for any thread count
/// and size, in order, out of order and of another width.
#[test]
fn rows_are_the_sources_whatever_the_threads() {
    for threads in [1, 2, 3, 8] {
        for (width, height) in [(1, 1), (3, 2), (640, 7), (100, 480), (1000, 33)] {
            pipelined(&Coords, width, height, threads, |rows| {
                let mut out = vec![Color::default(); width];
                for z in (1..=height as i32).rev() {
                    rows.row(z, &mut out);
                    assert_eq!(out, expected(width, z), "{threads} {width} {height} {z}");
                    if z % 5 == 0 {
                        rows.row(z + 3, &mut out);
                        assert_eq!(out, expected(width, z + 3));
                        let mut other = vec![Color::default(); width + 1];
                        rows.row(z, &mut other);
                        assert_eq!(other, expected(width + 1, z));
                    }
                }
            });
        }
    }
}

/// A driver that stops early leaves no thread waiting.
/// A source that notes which threads traced its rows, taking `cost`
/// per row.
struct Noting {
    cost: std::time::Duration,
    threads: Mutex<std::collections::HashSet<thread::ThreadId>>,
}
impl Tracer<f32> for Noting {
    fn pixel(&self, x: i32, z: i32) -> Color<f32> {
        Coords.pixel(x, z)
    }
    fn row_into(&self, z: i32, row: &mut [Color<f32>]) {
        lock(&self.threads).insert(thread::current().id());
        let until = std::time::Instant::now() + self.cost;
        while std::time::Instant::now() < until {
            hint::spin_loop();
        }
        Coords.row_into(z, row);
    }
}

/// Traces a 640x480 picture of `source` on two workers and says how
/// many threads traced it.
fn tracing_threads(source: &Noting) -> usize {
    let (w, h) = (640, 480);
    pipelined(source, w, h, 2, |rows| {
        let mut out = vec![Color::default(); w];
        for z in (1..=h as i32).rev() {
            rows.row(z, &mut out);
            assert_eq!(out, expected(w, z));
        }
    });
    let n = lock(&source.threads).len();
    n
}

/// A cheap picture (2 us a row, about 1 ms) is traced by the driver
/// alone: no worker is started (they were, and took blocks, before
/// [`SOLO_BUDGET`]).
///
/// The decision is made from the time the first blocks took, so a
/// run preempted for a time slice (a loaded machine: CI, other jobs)
/// rightly finds the picture expensive and starts the workers. The
/// test asks for one unhurried run in ten: code that starts workers
/// for a cheap picture fails all ten.
#[test]
fn a_cheap_picture_starts_no_workers() {
    let threads: Vec<usize> = (0..10)
        .map(|_| {
            let source = Noting {
                cost: std::time::Duration::from_micros(2),
                threads: Mutex::default(),
            };
            tracing_threads(&source)
        })
        .take_while(|&n| n != 1)
        .collect();
    assert!(threads.len() < 10, "threads of each run: {threads:?}");
}

/// An expensive picture (20 us a row, about 10 ms) starts them.
#[test]
fn an_expensive_picture_starts_the_workers() {
    let source = Noting {
        cost: std::time::Duration::from_micros(20),
        threads: Mutex::default(),
    };
    assert!(tracing_threads(&source) > 1);
}

/// A source whose top `cheap` rows cost nothing and the others
/// `cost` each; notes which thread traced each row.
struct CheapTop {
    cheap: usize,
    height: usize,
    cost: std::time::Duration,
    by: Mutex<std::collections::HashMap<i32, thread::ThreadId>>,
}
impl Tracer<f32> for CheapTop {
    fn pixel(&self, x: i32, z: i32) -> Color<f32> {
        Coords.pixel(x, z)
    }
    fn row_into(&self, z: i32, row: &mut [Color<f32>]) {
        lock(&self.by).insert(z, thread::current().id());
        if self.height - z as usize >= self.cheap {
            let until = std::time::Instant::now() + self.cost;
            while std::time::Instant::now() < until {
                hint::spin_loop();
            }
        }
        Coords.row_into(z, row);
    }
}

/// A picture whose top rows are cheap and the rest expensive (50 us
/// a row, about 22 ms) gets its workers after the first block and the
/// probe of the middle one, not once the driver has traced the cheap
/// top alone: while the driver pauses after its first row, workers
/// trace the blocks after it. The rows come out as traced on the
/// spot, the probe block's too.
#[test]
fn an_expensive_middle_starts_the_workers_at_once() {
    let (w, h) = (640, 480);
    let source = CheapTop {
        cheap: 40,
        height: h,
        cost: std::time::Duration::from_micros(50),
        by: Mutex::default(),
    };
    let driver = thread::current().id();
    pipelined(&source, w, h, 2, |rows| {
        let mut out = vec![Color::default(); w];
        for z in (1..=h as i32).rev() {
            rows.row(z, &mut out);
            assert_eq!(out, expected(w, z), "{z}");
            if z == h as i32 {
                thread::sleep(std::time::Duration::from_millis(200));
            }
        }
    });
    let by = lock(&source.by);
    assert_eq!(by.len(), h);
    // Blocks 1 to 8 (two rows each), which the driver traced alone
    // before it could judge the picture.
    let top: Vec<i32> = (h as i32 - 17..h as i32 - 1)
        .filter(|z| by[z] != driver)
        .collect();
    assert!(!top.is_empty(), "the driver traced rows 463..=478 alone");
}

#[test]
fn early_end_stops_the_workers() {
    for stop_at in [480, 300, 1] {
        let got = pipelined(&Coords, 64, 480, 4, |rows| {
            let mut out = vec![Color::default(); 64];
            for z in (stop_at..=480).rev() {
                rows.row(z, &mut out);
            }
            out
        });
        assert_eq!(got, expected(64, stop_at));
    }
}

/// A source of colours the palette and TGA bytes find hard: negative,
/// above 255 and far above, NaN, infinite, values near the cell
/// boundaries, runs of equal pixels.
struct Odd;
impl Tracer<f32> for Odd {
    fn pixel(&self, x: i32, z: i32) -> Color<f32> {
        let h = (x as u32).wrapping_mul(0x9e37_79b9) ^ (z as u32).wrapping_mul(0x85eb_ca6b);
        let h = h ^ (h >> 15);
        let channel = |k: u32| match (h >> k) % 16 {
            0 => f32::NAN,
            1 => -3.5,
            2 => 1e12,
            3 => -1e12,
            4 => f32::INFINITY,
            5 => 300.0 + (x % 7) as f32,
            6 => -600.0,
            7 => 1600.0,
            _ => ((h >> (k + 4)) % 256) as f32 + 0.5,
        };
        if x % 5 < 2 {
            // Runs of one colour.
            Color::new(40.0 + (z % 3) as f32, 80.0, 120.25)
        } else {
            Color::new(channel(0), channel(7), channel(14))
        }
    }
}

/// The TGA rows of a run.
struct Collect(Vec<u8>);
impl crate::ray::raytrace::TgaRows for Collect {
    fn write_row(&mut self, row: &[u8]) -> std::io::Result<()> {
        self.0.extend_from_slice(row);
        Ok(())
    }
}

/// The screen, the DAC and the TGA bytes of a run over `rows`.
fn run_over(
    settings: &crate::scene::RenderSettings,
    rows: &mut dyn RowSource<f32>,
) -> (Vec<u8>, Vec<[u8; 3]>, Vec<u8>, u32) {
    use crate::ray::raytrace::{ray_trace, Ending};
    let mut svga = crate::ray::RaySvga::new(crate::vesa::CardConfig::default());
    let mut tga = Collect(Vec::new());
    let mut rows = crate::ray::raytrace::KeepTrueColor {
        inner: rows,
        rgb: None,
    };
    let summary = ray_trace(settings, &mut rows, &mut svga, &mut tga, Ending::File).unwrap();
    let capture = svga.take_capture().unwrap();
    (
        capture.vram,
        capture.dac.to_vec(),
        tga.0,
        summary.colors_used,
    )
}

/// A picture of one colour, and whether its source says so; counts
/// the rows it traces.
struct OneColour {
    color: Color<f32>,
    says_so: bool,
    traced: AtomicUsize,
}
impl OneColour {
    fn new(color: Color<f32>, says_so: bool) -> Self {
        OneColour {
            color,
            says_so,
            traced: AtomicUsize::new(0),
        }
    }
}
impl Tracer<f32> for OneColour {
    fn pixel(&self, _x: i32, _z: i32) -> Color<f32> {
        self.color
    }
    fn row_into(&self, _z: i32, row: &mut [Color<f32>]) {
        self.traced.fetch_add(1, Ordering::SeqCst);
        row.fill(self.color);
    }
    fn uniform(&self) -> Option<Color<f32>> {
        self.says_so.then_some(self.color)
    }
}

/// A source that knows its picture is one colour is not traced at all
/// (no row, no thread), and the run gives the bytes of the same
/// picture traced row by row: colour and grey mode, palettes, spreads
/// (negative too), colours the bytes and cells find hard.
#[test]
fn a_uniform_picture_is_not_traced_and_gives_the_same_bytes() {
    let colours = [
        Color::new(40.0, 40.0, 40.0),
        Color::new(0.0, 0.0, 0.0),
        Color::new(255.9, 0.5, 128.0),
        Color::new(f32::NAN, 300.0, -5.0),
        Color::new(1e12, -1e12, f32::INFINITY),
    ];
    for colour in colours {
        for settings in palette_cases() {
            let (bw, a, spread) = (settings.bw, settings.palette_size, settings.spread);
            let (width, height) = settings.resolution();
            let (width, height) = (width as usize, height as usize);
            let want = run_over(&settings, &mut OnTheSpot(&OneColour::new(colour, false)));
            for threads in [1, 2] {
                let source = OneColour::new(colour, true);
                let prepare = Prepare::for_settings(&settings);
                let got = pipelined_preparing(&source, width, height, threads, prepare, |rows| {
                    run_over(&settings, rows)
                });
                let what = format!("{colour:?} bw {bw} A {a} spread {spread} threads {threads}");
                assert!(got == want, "{what}");
                assert_eq!(source.traced.load(Ordering::SeqCst), 0, "{what}");
            }
        }
    }
}

/// Without `#define Diffuse` the fast tracer knows its picture: the
/// ambient, in every kernel; with it, it does not.
#[test]
fn without_diffuse_the_fast_tracer_is_uniform() {
    use crate::paths::fast::{FastTracer, Listing};
    use crate::paths::robust::Robust;
    use crate::ray::trace::Features;
    let mut world: crate::ray::trace::World<f32> = crate::scene::Scene::figure1().world();
    assert_eq!(FastTracer::<f32, Listing>::new(&world).uniform(), None);
    world.features = Features::all() - Features::DIFFUSE;
    let ambient = world.ambient;
    let listing = FastTracer::<f32, Listing>::new(&world);
    let robust = FastTracer::<f32, Robust>::new(&world);
    assert_eq!(listing.uniform(), Some(ambient));
    assert_eq!(robust.uniform(), Some(ambient));
    for (x, z) in [(0, 1), (320, 240), (639, 480), (17, 100)] {
        assert_eq!(listing.pixel(x, z), ambient);
        assert_eq!(robust.pixel(x, z), ambient);
    }
}

/// Render settings for the byte tests: colour and grey mode, palette
/// sizes `A` and visibilities `A0`, spreads (negative too) and
/// searches.
fn palette_cases() -> impl Iterator<Item = crate::scene::RenderSettings> {
    [
        (false, 63, 10, 0, 1),
        (false, 1, 0, 2, 3),
        (false, 255, 255, 0, 0),
        (false, 7, 3, -1, 2),
        (false, 31, 0, 5, 9),
        (true, 63, 10, 0, 1),
    ]
    .into_iter()
    .map(|(bw, a, a0, spread, search)| crate::scene::RenderSettings {
        bw,
        palette_size: a,
        visibility: a0,
        spread,
        search,
        ..crate::scene::RenderSettings::default()
    })
}

/// Rows whose TGA bytes and palette cells the workers made give the
/// bytes the driver makes from the colours: colour and grey mode,
/// palette sizes and visibilities, spreads (negative too) and
/// searches, thread counts; bytes made for another palette are not
/// used.
#[test]
fn prepared_rows_give_the_drivers_bytes() {
    use crate::ray::palette::CellIndexer;
    for settings in palette_cases() {
        let (bw, a, a0, spread) = (
            settings.bw,
            settings.palette_size,
            settings.visibility,
            settings.spread,
        );
        let (width, height) = settings.resolution();
        let (width, height) = (width as usize, height as usize);
        let want = run_over(&settings, &mut OnTheSpot(&Odd));
        for threads in [1, 2, 3] {
            let prepare = Prepare::for_settings(&settings);
            let got = pipelined_preparing(&Odd, width, height, threads, prepare, |rows| {
                run_over(&settings, rows)
            });
            assert!(
                got == want,
                "bw {bw} A {a} A0 {a0} spread {spread} threads {threads}"
            );
        }
        // Another palette's cells, and grey bytes in colour mode (or the
        // other way round), are not taken.
        for prepare in [
            Prepare::Color(CellIndexer::new(a % 200 + 2, 0)),
            if bw {
                Prepare::Color(CellIndexer::new(a, a0))
            } else {
                Prepare::Grey
            },
        ] {
            let got = pipelined_preparing(&Odd, width, height, 2, prepare, |rows| {
                run_over(&settings, rows)
            });
            assert!(got == want, "bw {bw} A {a}: another preparation");
        }
    }
}
