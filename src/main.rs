//! `vesaray`: the command line. Thin: it parses arguments, calls the
//! library, and maps errors to exit statuses (2 bad input, 1 I/O).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use vesaray::render::{render, Outputs};
use vesaray::scene::{check_mode, parse_features, Scene};
use vesaray::vesa::CardConfig;

/// RAY (Dr. Dobb's Journal, 1994), faithfully: the ray tracer, its
/// associative palette and TARGA files, on an emulated VESA Super VGA card.
///
/// With no command, renders Figure 1 of the article to `ray1.tga` in the
/// current directory.
#[derive(Parser, Debug)]
#[command(name = "vesaray", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Trace a scene as RAY does when given a file name, and write the
    /// picture, the screen, video memory and the DAC.
    ///
    /// Prints `Colors used : N` like the original. Without SCENE the
    /// built-in Figure 1 scene (Listing Two) is traced.
    Render(RenderArgs),
}

/// Options shared by commands that run RAY on the card.
#[derive(Args, Debug, Clone)]
struct CardArgs {
    /// Video memory of the emulated card in KiB (256 to 4096, a multiple of 64).
    #[arg(long, value_name = "KIB", default_value_t = 2048)]
    vram_kib: u32,
    /// Window granularity of the emulated card in KiB (4, 16, 32 or 64).
    #[arg(long, value_name = "KIB", default_value_t = 64)]
    granularity: u32,
}

/// Options that override the scene's `[render]` table.
#[derive(Args, Debug, Clone)]
struct SceneArgs {
    /// Scene file (TOML); the built-in Figure 1 scene when absent.
    scene: Option<PathBuf>,
    /// VESA mode: 0x100, 0x101, 0x103, 0x105 or 0x107 (hex or decimal).
    #[arg(long, value_parser = parse_mode)]
    mode: Option<u16>,
    /// Grey scale: the BW palette and a type-1 (colour-mapped) TGA.
    #[arg(long)]
    bw: bool,
    /// Spread of the associative palette (0 to 255).
    #[arg(long, value_parser = clap::value_parser!(i32).range(0..=255))]
    spread: Option<i32>,
    /// Search radius of the associative palette once it is full (0 to 255).
    #[arg(long, value_parser = clap::value_parser!(i32).range(0..=255))]
    search: Option<i32>,
    /// RAY.H's switches, comma-separated: diffuse,specular,shadow,reflections
    /// (an empty list turns all off).
    #[arg(long, value_name = "LIST")]
    features: Option<String>,
    /// Size A of the associative palette table (1 to 255; default 63).
    #[arg(long, value_name = "A", value_parser = clap::value_parser!(u16).range(1..=255))]
    palette_size: Option<u16>,
    /// Visibility threshold A0 (0 to A; default 10).
    #[arg(long, value_name = "A0", value_parser = clap::value_parser!(u16).range(0..=255))]
    visibility: Option<u16>,
}

#[derive(Args, Debug)]
struct RenderArgs {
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
}

fn parse_mode(s: &str) -> Result<u16, String> {
    let t = s.trim();
    let value = match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        Some(hex) => i64::from_str_radix(hex, 16),
        None => t.parse::<i64>(),
    }
    .map_err(|_| format!("`{s}` is not a mode number (e.g. 0x101)"))?;
    check_mode(value)
}

/// A failure: the message for stderr and the exit status.
struct Failure {
    message: String,
    code: u8,
}

impl Failure {
    fn input(message: impl ToString) -> Failure {
        Failure {
            message: message.to_string(),
            code: 2,
        }
    }
}

impl SceneArgs {
    /// The scene with the command-line overrides applied.
    fn load(&self) -> Result<Scene, Failure> {
        let mut scene = match &self.scene {
            Some(path) => Scene::load(path).map_err(|e| Failure {
                code: match e {
                    vesaray::scene::SceneError::Io { .. } => 1,
                    _ => 2,
                },
                message: e.to_string(),
            })?,
            None => Scene::figure1(),
        };
        let r = &mut scene.render;
        if let Some(m) = self.mode {
            r.mode = m;
        }
        if self.bw {
            r.bw = true;
        }
        if let Some(s) = self.spread {
            r.spread = s;
        }
        if let Some(s) = self.search {
            r.search = s;
        }
        if let Some(list) = &self.features {
            r.features = parse_features(list.split(',')).map_err(Failure::input)?;
        }
        if let Some(a) = self.palette_size {
            r.palette_size = a as usize;
        }
        if let Some(a0) = self.visibility {
            r.visibility = a0 as usize;
        }
        if r.visibility > r.palette_size {
            return Err(Failure::input(format!(
                "visibility (A0 = {}) must not exceed palette_size (A = {})",
                r.visibility, r.palette_size
            )));
        }
        Ok(scene)
    }
}

impl CardArgs {
    fn config(&self) -> Result<CardConfig, Failure> {
        CardConfig::new(self.vram_kib, self.granularity).map_err(Failure::input)
    }
}

fn run_render(args: &RenderArgs) -> Result<(), Failure> {
    let scene = args.scene.load()?;
    let card = args.card.config()?;
    let outputs = Outputs {
        tga: args.tga.clone(),
        png: args.png.clone(),
        screen_png: args.screen_png.clone(),
        vram: args.vram.clone(),
        dac: args.dac.clone(),
    };
    let rendered = render(&scene, card, &outputs).map_err(|e| Failure {
        code: e.exit_code() as u8,
        message: e.to_string(),
    })?;
    println!("{}", rendered.summary.colors_line());
    Ok(())
}

/// `vesaray` with no command: Figure 1 to `ray1.tga`, like RAY1.EXE.
fn run_default() -> Result<(), Failure> {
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
    println!("{}", rendered.summary.colors_line());
    eprintln!("vesaray: wrote {}", path.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        None => run_default(),
        Some(Command::Render(args)) => run_render(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("vesaray: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
