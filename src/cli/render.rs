//! `vesaray render` and the default command.

use std::path::PathBuf;

use clap::Args;

use super::args::{CardArgs, Failure, SceneArgs};
use super::stdout::print_line;
use vesaray::paths::engine::{Engine, Precision};
use vesaray::run::render::{render, render_reading, Outputs};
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
    #[command(flatten)]
    card: CardArgs,
    #[command(flatten)]
    engine: EngineArgs,
}

/// How the picture is traced.
#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Arithmetic: faithful (f32, the original's bytes), f64 (the
    /// listing in double precision) or robust (f32, improved sphere test
    /// and normal-offset shadow and reflection origins).
    #[arg(long, value_name = "P", default_value = "faithful", value_parser = parse_precision)]
    pub precision: Precision,
    /// The plain port, pixel by pixel on one thread, instead of the
    /// (byte-identical) fast path.
    #[arg(long)]
    pub faithful: bool,
    /// Tracing threads of the fast path, besides the thread that runs the
    /// palette, screen and TGA writes in raster order (default: one per
    /// core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
}

impl EngineArgs {
    /// The engine.
    pub fn engine(&self) -> Engine {
        Engine {
            precision: self.precision,
            plain: self.faithful,
            threads: self.threads.map(usize::from),
        }
    }
}

fn parse_precision(s: &str) -> Result<Precision, String> {
    s.parse()
        .map_err(|e: vesaray::paths::engine::PrecisionError| e.to_string())
}

/// Runs `vesaray render`.
pub fn run(args: &RenderArgs) -> Result<(), Failure> {
    let scene = args.scene.load()?;
    let card = args.card.config()?;
    args.scene.check_card(&scene, &card)?;
    let outputs = Outputs {
        tga: args.tga.clone(),
        png: args.png.clone(),
        screen_png: args.screen_png.clone(),
        vram: args.vram.clone(),
        dac: args.dac.clone(),
    };
    let inputs: Vec<(&str, &std::path::Path)> = args
        .scene
        .scene
        .iter()
        .map(|p| ("the scene file", p.as_path()))
        .collect();
    let rendered =
        render_reading(&scene, card, &inputs, &outputs, &args.engine.engine()).map_err(|e| {
            Failure {
                code: e.exit_code() as u8,
                message: e.to_string(),
            }
        })?;
    print_line(&rendered.summary.colors_line())?;
    Ok(())
}

/// `vesaray` with no command: Figure 1 to `ray1.tga`, like RAY1.EXE.
pub fn run_default() -> Result<(), Failure> {
    let path = PathBuf::from("ray1.tga");
    eprintln!(
        "vesaray: rendering Figure 1 of the article (Listing Two) to {}",
        path.display()
    );
    let outputs = Outputs {
        tga: Some(path.clone()),
        ..Outputs::default()
    };
    let rendered =
        render(&Scene::figure1(), CardConfig::default(), &outputs).map_err(|e| Failure {
            code: e.exit_code() as u8,
            message: e.to_string(),
        })?;
    print_line(&rendered.summary.colors_line())?;
    eprintln!("vesaray: wrote {}", path.display());
    Ok(())
}
