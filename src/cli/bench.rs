//! `vesaray bench`: run time against error, as a table, JSON and a plot.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::Args;

use super::args::{parse_seconds, Failure};
use super::progress::Progress;
use super::stdout::Report;
use vesaray::paths::engine::TracePath;
use vesaray::run::notice::note;
use vesaray::run::output::Plan;
use vesaray::run::render::write_png;
use vesaray::scene::quote::{quote, quote_path};
use vesaray::scene::Scene;
use vesaray::study::bench::{self, BenchScene, Repeats, BENCH_PATHS};

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scene files (TOML, at most 64 MiB each); default: Figure 1 and
    /// scenes/many-*.toml.
    scenes: Vec<PathBuf>,
    /// Print JSON (one object per path and scene) instead of the table.
    #[arg(long)]
    json: bool,
    /// Write a PNG plot of run time against error.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// The scale sweep instead: Figure 1 (or the first scene) scaled about
    /// the camera by 0.01, 1, 3.7, 10, 1000 and 1e5; per path the share of
    /// pixels that differ from the f64 image.
    #[arg(long)]
    sweep: bool,
    /// Paths, comma-separated: plain (the plain port, `render --plain`),
    /// fast, robust, f64.
    #[arg(long, value_name = "LIST", default_value = "plain,fast,robust,f64")]
    paths: String,
    /// At most this many runs per path and scene (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 7, value_parser = clap::value_parser!(u32).range(1..=1000))]
    runs: u32,
    /// No new run of a path on a scene starts after this many seconds (0
    /// to 86400).
    #[arg(long, value_name = "S", default_value_t = 3.0, value_parser = parse_seconds)]
    budget: f64,
    /// Tracing threads of the fast path, besides the thread that runs the
    /// palette, screen and TGA writes in raster order (default: one per
    /// core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
    /// A quick look, in a few seconds: Figure 1 only (unless scenes are
    /// named), at most 3 runs per path, no new run after 0.5 s.
    #[arg(long, conflicts_with = "sweep")]
    quick: bool,
    /// Draw --plot from TABLE, the table of an earlier run (as bench
    /// prints it), instead of running anything.
    #[arg(long, value_name = "TABLE", requires = "plot", conflicts_with_all = ["sweep", "quick", "json"])]
    from_table: Option<PathBuf>,
}

/// `--from-table`: the plot of a table printed earlier.
fn replot(table: &Path, plot: &Path) -> Result<(), Failure> {
    let text = std::fs::read_to_string(table)
        .map_err(|e| Failure::io(format!("{}: {e}", quote_path(table))))?;
    let ms = bench::parse_table(&text)
        .map_err(|e| Failure::input(format!("{}: {e}", quote_path(table))))?;
    if ms.is_empty() {
        return Err(Failure::input(format!(
            "{}: no row of a bench table",
            quote_path(table)
        )));
    }
    let mut plan = Plan::new();
    plan.input("the table", table).output("--plot", plot);
    let Some(file) = plan.open()?.take("--plot") else {
        return Err(Failure::io("--plot: the plot was not planned".to_string()));
    };
    let img = bench::plot(&ms).map_err(Failure::io)?;
    write_png(file, img.as_raw(), img.width(), img.height()).map_err(Failure::io)
}

/// `--quick`'s most runs per path and scene.
const QUICK_RUNS: u32 = 3;
/// `--quick`'s budget per path and scene, seconds.
const QUICK_BUDGET: f64 = 0.5;

/// Says, before the work, how long it will take
/// ([`bench::predict`]: each path timed once on Figure 1, the fast path
/// on every scene, the others scaled by each scene's work). For a person
/// watching, as the progress bar: only when standard error is a
/// terminal.
fn announce(scenes: &[BenchScene], paths: &[TracePath], repeats: &Repeats, quick: bool) {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return;
    }
    let n = scenes.len() * paths.len();
    let hint = if quick {
        ""
    } else {
        "; --quick looks in a few seconds"
    };
    let Ok(total) = bench::predict(scenes, paths, repeats) else {
        return;
    };
    note(&format!(
        "bench: {n} measurements ({} scene(s) x {} path(s)), each at most {} runs and no new \
         run after {} s: about {} s{hint}",
        scenes.len(),
        paths.len(),
        repeats.runs,
        repeats.budget.as_secs_f64(),
        round_seconds(total.as_secs_f64())
    ));
}

/// Seconds for a message: whole above 10, one decimal below.
fn round_seconds(s: f64) -> String {
    if s >= 10.0 {
        format!("{s:.0}")
    } else {
        format!("{s:.1}")
    }
}

/// The default scenes: Figure 1, then `scenes/many-*.toml` (in the
/// current directory, else in the source tree), by object count; and
/// the files read.
fn default_scenes() -> Result<(Vec<BenchScene>, Vec<PathBuf>), Failure> {
    let mut out = vec![BenchScene {
        name: "figure1".into(),
        scene: Scene::figure1(),
    }];
    let local = Path::new("scenes");
    let dir = if local.is_dir() {
        local.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension().is_some_and(|x| x == "toml")
                        && p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.starts_with("many-"))
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort_by_key(|p| {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let n: u64 = stem
            .trim_start_matches("many-")
            .split('-')
            .next()
            .and_then(|n| n.parse().ok())
            .unwrap_or(u64::MAX);
        (n, stem.to_string())
    });
    for f in &files {
        out.push(load(f)?);
    }
    Ok((out, files))
}

fn load(path: &Path) -> Result<BenchScene, Failure> {
    let scene = Scene::load(path).map_err(Failure::from)?;
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    Ok(BenchScene { name, scene })
}

fn run_failure(e: impl ToString) -> Failure {
    Failure::input(e)
}

/// Runs `vesaray bench`.
pub fn run(args: &BenchArgs) -> Result<(), Failure> {
    if let (Some(table), Some(plot)) = (&args.from_table, &args.plot) {
        return replot(table, plot);
    }
    let paths: Vec<TracePath> = args
        .paths
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            // `faithful`: the plain port's old name, still accepted.
            let name = if s.trim() == "faithful" { "plain" } else { s };
            TracePath::from_name(name)
                .filter(|p| BENCH_PATHS.contains(p))
                .ok_or_else(|| {
                    Failure::input(format!(
                        "unknown path `{}`, expected plain, fast, robust or f64",
                        quote(s)
                    ))
                })
        })
        .collect::<Result<_, _>>()?;
    let (scenes, read) = if args.scenes.is_empty() && args.quick {
        let figure1 = BenchScene {
            name: "figure1".into(),
            scene: Scene::figure1(),
        };
        (vec![figure1], Vec::new())
    } else if args.scenes.is_empty() {
        default_scenes()?
    } else {
        let scenes = args
            .scenes
            .iter()
            .map(|p| load(p))
            .collect::<Result<_, _>>()?;
        (scenes, args.scenes.clone())
    };
    // The plot's file before the work: an unwritable path (or a scene
    // file) fails at once.
    let mut plan = Plan::new();
    for path in &read {
        plan.input("the scene file", path);
    }
    if let Some(path) = &args.plot {
        plan.output("--plot", path);
    }
    let plot_file = plan.open()?.take("--plot");
    let threads = args.threads.map(usize::from);
    let mut out = Printer {
        keep_going: args.plot.is_some(),
        closed: false,
        report: Report::new(args.plot.as_deref()),
    };
    if args.sweep {
        return sweep(args, &scenes[0], &paths, threads, &mut out);
    }
    let (runs, budget) = if args.quick {
        (args.runs.min(QUICK_RUNS), args.budget.min(QUICK_BUDGET))
    } else {
        (args.runs, args.budget)
    };
    let repeats = Repeats {
        runs: runs as usize,
        budget: Duration::from_secs_f64(budget),
        threads,
    };
    announce(&scenes, &paths, &repeats, args.quick);
    if !args.json {
        out.line(&bench::table_header())?;
    }
    let mut failed = None;
    let mut progress =
        Progress::new("bench", (scenes.len() * paths.len()) as u64, "measurements").at_once();
    let mut done = 0;
    let ms = bench::measure(&scenes, &paths, &repeats, |m| {
        done += 1;
        progress.set(done);
        if args.json {
            return ControlFlow::Continue(());
        }
        stop_on(
            progress.suspend(|| out.line(&bench::table_row(m))),
            &mut failed,
        )
    })
    .map_err(run_failure)?;
    progress.finish();
    if let Some(f) = failed {
        return Err(f);
    }
    if args.json {
        out.line(&bench::to_json(&ms))?;
    }
    if let Some(file) = plot_file {
        let img = bench::plot(&ms).map_err(Failure::io)?;
        write_png(file, img.as_raw(), img.width(), img.height()).map_err(Failure::io)?;
    }
    Ok(())
}

/// `bench --sweep`: the scale sweep of `scene`, a row per scale.
fn sweep(
    args: &BenchArgs,
    scene: &BenchScene,
    paths: &[TracePath],
    threads: Option<usize>,
    out: &mut Printer,
) -> Result<(), Failure> {
    out.line(&format!(
        "scale sweep of {} (share of pixels differing from f64, max channel difference)",
        scene.name
    ))?;
    let names: Vec<&str> = paths.iter().map(|p| p.name()).collect();
    out.line(&format!(
        "{:>8}  {}",
        "scale",
        names.iter().map(|n| format!("{n:>20}")).collect::<String>()
    ))?;
    let mut failed = None;
    let mut progress =
        Progress::new("bench --sweep", bench::SWEEP_SCALES.len() as u64, "scales").at_once();
    let mut done = 0;
    let rows = bench::sweep(&scene.scene, &bench::SWEEP_SCALES, paths, threads, |row| {
        done += 1;
        progress.set(done);
        if args.json {
            return ControlFlow::Continue(());
        }
        let cells: String = row
            .paths
            .iter()
            .map(|(_, share, max)| format!("{:>14.4}% {:>4}", share * 100.0, max))
            .collect();
        let line = format!("{:>8}  {cells}", row.scale);
        stop_on(progress.suspend(|| out.line(&line)), &mut failed)
    })
    .map_err(run_failure)?;
    progress.finish();
    if let Some(f) = failed {
        return Err(f);
    }
    if args.json {
        out.line(&serde_json::to_string_pretty(&rows).unwrap_or_default())?;
    }
    Ok(())
}

/// Goes on after `printed`, or keeps its failure in `failed` and stops.
fn stop_on(printed: Result<(), Failure>, failed: &mut Option<Failure>) -> ControlFlow<()> {
    match printed {
        Ok(()) => ControlFlow::Continue(()),
        Err(f) => {
            *failed = Some(f);
            ControlFlow::Break(())
        }
    }
}

/// Standard output of a bench run. A closed pipe ends the run at once,
/// quietly, unless a plot is asked for (`keep_going`): then the run goes
/// on without printing, and the plot is written.
struct Printer {
    keep_going: bool,
    closed: bool,
    /// Standard output, or standard error when the plot is `-`.
    report: Report,
}

impl Printer {
    /// Prints `line`, or says why the run must end.
    fn line(&mut self, line: &str) -> Result<(), Failure> {
        if self.closed {
            return Ok(());
        }
        match self.report.print_line(line) {
            Err(f) if f.is_quiet() && self.keep_going => {
                self.closed = true;
                Ok(())
            }
            other => other,
        }
    }
}
