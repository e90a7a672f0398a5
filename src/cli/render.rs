//! `vesaray render` and the default command.

use std::path::PathBuf;
use std::time::{Duration, Instant};
use vesaray::scene::quote::quote_path;

use clap::Args;

use super::args::{CardArgs, Failure, SceneArgs};
use super::progress::Progress;
use super::stdout::Report;
use vesaray::live::animation::{GifPace, DEFAULT_FPS, MAX_FPS};
use vesaray::live::cost::{quick_picture_work, rows_per_counted_row, Work};
use vesaray::live::pace::Speed;
use vesaray::paths::engine::{Engine, Precision, TracePath};
use vesaray::run::notice::note;
use vesaray::run::render::{render, render_observed, Outputs, Rendered};
use vesaray::scene::Scene;
use vesaray::vesa::CardConfig;

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Write the TGA file here (type 2; type 1 with --bw).
    #[arg(long, value_name = "FILE")]
    tga: Option<PathBuf>,
    /// Write the true-colour picture as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Write what the screen shows (video memory through the DAC) as PNG.
    #[arg(long, value_name = "FILE")]
    screen_png: Option<PathBuf>,
    /// Write the displayed page of video memory (YResolution rows of
    /// BytesPerScanLine bytes).
    #[arg(long, value_name = "FILE")]
    vram: Option<PathBuf>,
    /// Write the DAC at the end of the run (768 bytes of 6-bit R, G, B).
    #[arg(long, value_name = "FILE")]
    dac: Option<PathBuf>,
    /// Print a JSON summary (colours used, palette activations, files
    /// written, wall time, the 486 estimate) instead of `Colors used : N`.
    #[arg(long)]
    json: bool,
    /// Write the run as an animated GIF: the screen with the DAC of each
    /// moment, paced by the cost model at --speed, the picture held 3 s
    /// (at most 10000 frames and 256 MiB, else an error and no file).
    #[arg(long, value_name = "FILE")]
    gif: Option<PathBuf>,
    /// The pace of --gif: instant, 486dx33, 486sx25 or Nx (N times the
    /// 486DX-33 estimate, 0.01 to 1000000).
    #[arg(long, default_value = "20x", requires = "gif",
          value_parser = super::hints::hinted(super::play::parse_speed, super::hints::SPEEDS),
          hide_possible_values = true)]
    speed: Speed,
    /// Frames per second of --gif.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_FPS, requires = "gif",
          value_parser = clap::value_parser!(u32).range(1..=MAX_FPS as i64))]
    fps: u32,
    #[command(flatten)]
    card: CardArgs,
    #[command(flatten)]
    engine: EngineArgs,
}

/// How the picture is traced.
#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Arithmetic: f32 (the original's bytes), f64 (the listing in double
    /// precision) or robust (f32, improved sphere test and normal-offset
    /// shadow and reflection origins).
    #[arg(long, value_name = "P", default_value = "f32", ignore_case = true, value_parser = precision_parser())]
    pub precision: Precision,
    /// The plain port, pixel by pixel on one thread, instead of the
    /// (byte-identical) fast path; f32 or f64 only.
    #[arg(long, alias = "faithful", conflicts_with = "threads")]
    pub plain: bool,
    /// Tracing threads of the fast path, besides the thread that runs the
    /// palette, screen and TGA writes in raster order (default: one per
    /// core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
}

impl EngineArgs {
    /// The engine; `--plain` with `--precision robust` (which has no
    /// plain form) is refused.
    pub fn engine(&self) -> Result<Engine, Failure> {
        let path = TracePath::of(self.precision, self.plain).ok_or_else(|| {
            Failure::input(
                "--plain cannot be used with --precision robust: the robust path has no plain \
                 form (use --plain with --precision f32 or f64)",
            )
        })?;
        Ok(Engine {
            path,
            threads: self.threads.map(usize::from),
        })
    }
}

/// `--precision`'s values for clap (help, completions, its errors):
/// `f32`, `f64`, `robust`; the old spellings `faithful` (f32) and
/// `double` (f64) are hidden aliases.
fn precision_parser() -> impl clap::builder::TypedValueParser<Value = Precision> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new([
        PossibleValue::new("f32")
            .alias("faithful")
            .help("the listing's f32 arithmetic: the original's bytes"),
        PossibleValue::new("f64")
            .alias("double")
            .help("the listing in double precision"),
        PossibleValue::new("robust").help("f32 with the robust sphere test and origins"),
    ])
    .try_map(|s| s.parse::<Precision>())
}

/// Runs `vesaray render`.
pub fn run(args: &RenderArgs) -> Result<(), Failure> {
    let scene = args.scene.load()?;
    let card = args.card.config()?;
    args.scene.check_card(&scene, &card)?;
    let engine = args.engine.engine()?;
    let outputs = Outputs {
        tga: args.tga.clone(),
        png: args.png.clone(),
        screen_png: args.screen_png.clone(),
        vram: args.vram.clone(),
        dac: args.dac.clone(),
        gif: args.gif.clone(),
        gif_pace: GifPace {
            speed: args.speed,
            fps: args.fps,
        },
    };
    let inputs: Vec<(&str, &std::path::Path)> = args
        .scene
        .scene
        .iter()
        .map(|p| ("the scene file", p.as_path()))
        .collect();
    let render = || {
        let start = Instant::now();
        let (_, height) = scene.render.resolution();
        let mut progress = Progress::new("render", height.into(), "rows");
        let rendered = render_observed(&scene, card, &inputs, &outputs, &engine, &mut |n| {
            progress.set(n.into())
        });
        progress.finish();
        rendered
            .map(|r| (r, start.elapsed()))
            .map_err(Failure::from)
    };
    let (rendered, wall, work) = if args.json {
        // The cost model's work on the other core, beside the run; on a
        // large scene, the operations of some rows only (the JSON says so).
        let every = rows_per_counted_row(&scene);
        std::thread::scope(|s| {
            let work = s.spawn(|| quick_picture_work(&scene, every));
            let (rendered, wall) = render()?;
            let work = work
                .join()
                .map_err(|_| Failure::io("the 486 estimate's thread failed"))?;
            Ok::<_, Failure>((rendered, wall, Some(work)))
        })?
    } else {
        let (rendered, wall) = render()?;
        (rendered, wall, None)
    };
    let named = outputs.named();
    let report = Report::new(named.iter().map(|(_, p)| p.as_path()));
    match work {
        Some(work) => {
            let summary = summary_json(&rendered, &engine, &named, wall, &work, &scene);
            let text = serde_json::to_string_pretty(&summary).map_err(Failure::io)?;
            report.print_line(&text)?;
        }
        None => report.print_line(&rendered.summary.colors_line())?,
    }
    // After standard output: a closed pipe ends the run quietly.
    if named.is_empty() {
        note(
            "wrote no file; name one with --tga FILE, --png FILE, --screen-png FILE, \
             --vram FILE, --dac FILE or --gif FILE",
        );
    }
    Ok(())
}

/// `render --json`'s document. `activations` (the run's
/// `VESA_ActivatePalette` calls: the palette's, and one before and one
/// after the rows) comes from the cost model's palette meter, which sees
/// the f32 colours: it is given for `--precision f32` only (null
/// otherwise). When the floating-point operations were counted on some
/// rows only ([`quick_picture_work`]), `estimate_counted_rows` says how
/// many of how many (`vesaray estimate` counts every row); the key is
/// absent when every row was counted.
fn summary_json(
    rendered: &Rendered,
    engine: &Engine,
    named: &[(&str, &PathBuf)],
    wall: Duration,
    (work, counted_rows): &(Work, u32),
    scene: &Scene,
) -> serde_json::Value {
    let files: Vec<serde_json::Value> = named
        .iter()
        // A name that is not UTF-8 is shown with U+FFFD for its bad bytes
        // (JSON strings are Unicode); serializing the path would fail.
        .map(|(option, path)| {
            serde_json::json!({ "option": option, "path": path.to_string_lossy() })
        })
        .collect();
    let precision = engine.path.precision();
    let activations = (precision == Precision::F32).then_some(work.activations + 2);
    let mut summary = serde_json::json!({
        "colors_used": rendered.summary.colors_used,
        "activations": activations,
        "files": files,
        "wall_seconds": wall.as_secs_f64(),
        "precision": precision.name(),
        "plain": engine.path.is_plain(),
        "mode": format!("{:#x}", scene.render.mode),
        "estimate": super::estimate::estimates_json(work),
    });
    let (_, height) = scene.render.resolution();
    if *counted_rows < u32::from(height) {
        summary["estimate_counted_rows"] = serde_json::json!({
            "counted": counted_rows,
            "of": height,
        });
    }
    summary
}

/// `vesaray` with no command: Figure 1 to `ray1.tga`, like RAY1.EXE.
pub fn run_default() -> Result<(), Failure> {
    let path = PathBuf::from("ray1.tga");
    note(&format!(
        "rendering Figure 1 of the article (Listing Two) to {}",
        quote_path(&path)
    ));
    let outputs = Outputs {
        tga: Some(path.clone()),
        ..Outputs::default()
    };
    let rendered =
        render(&Scene::figure1(), CardConfig::default(), &outputs).map_err(Failure::from)?;
    super::stdout::print_line(&rendered.summary.colors_line())?;
    note(&format!("wrote {}", quote_path(&path)));
    Ok(())
}
