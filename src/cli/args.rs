//! Options shared by several commands, and how failures are reported.

use std::path::PathBuf;
use vesaray::scene::quote::quote_path;

use clap::Args;

use vesaray::ray::raysvga::SetModeReason;
use vesaray::ray::SetModeError;
use vesaray::scene::{parse_features, parse_ray_mode, Scene};
use vesaray::vesa::CardConfig;

/// Options shared by commands that run RAY on the card.
#[derive(Args, Debug, Clone)]
pub struct CardArgs {
    /// Video memory of the emulated card in KiB (256 to 4096, a multiple of 64).
    #[arg(long, value_name = "KIB", default_value_t = 2048, value_parser = parse_vram_kib)]
    pub vram_kib: u32,
    /// Window granularity of the emulated card in KiB (4, 16, 32 or 64).
    #[arg(long, value_name = "KIB", default_value_t = 64, value_parser = parse_granularity)]
    pub granularity: u32,
}

/// Options that override the scene's `[render]` table.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// Scene file (TOML, at most 64 MiB); the built-in Figure 1 scene when
    /// absent.
    pub scene: Option<PathBuf>,
    /// VESA mode: 0x100, 0x101, 0x103, 0x105 or 0x107 (also written 101h,
    /// or 257 in decimal).
    #[arg(long, value_parser = super::hints::ray_mode(), hide_possible_values = true)]
    pub mode: Option<u16>,
    /// Grey scale: RAY's BW palette of 256 grey levels.
    #[arg(long)]
    pub bw: bool,
    /// Spread of the associative palette (0 to 255).
    #[arg(long, value_parser = clap::value_parser!(i32).range(0..=255))]
    pub spread: Option<i32>,
    /// Search radius of the associative palette once it is full (0 to 255).
    #[arg(long, value_parser = clap::value_parser!(i32).range(0..=255))]
    pub search: Option<i32>,
    /// RAY.H's switches, comma-separated: diffuse,specular,shadow,reflections
    /// (`all`, or `none`/an empty list to turn all off).
    #[arg(long, value_name = "LIST", value_parser = parse_feature_list)]
    pub features: Option<String>,
    /// Size A of the associative palette table (1 to 255; default 63).
    #[arg(long, value_name = "A", value_parser = clap::value_parser!(u16).range(1..=255))]
    pub palette_size: Option<u16>,
    /// Visibility threshold A0 (0 to A; default 10).
    #[arg(long, value_name = "A0", value_parser = clap::value_parser!(u16).range(0..=255))]
    pub visibility: Option<u16>,
}

/// Parses `--mode` ([`parse_ray_mode`]: `0x101`, `101h`, `257`); only
/// RAY's 256-colour modes.
pub fn parse_mode(s: &str) -> Result<u16, String> {
    parse_ray_mode(s).map_err(|e| e.to_string())
}

/// Parses `--vram-kib`: a size the card model accepts.
pub fn parse_vram_kib(s: &str) -> Result<u32, String> {
    let kib = parse_kib(s)?;
    CardConfig::new(kib, CardConfig::default().granularity_kib)
        .map(|_| kib)
        .map_err(|e| e.to_string())
}

/// Parses `--granularity`: a window granularity the card model accepts.
pub fn parse_granularity(s: &str) -> Result<u32, String> {
    let kib = parse_kib(s)?;
    CardConfig::new(CardConfig::default().vram_kib, kib)
        .map(|_| kib)
        .map_err(|e| e.to_string())
}

/// A whole number of KiB.
fn parse_kib(s: &str) -> Result<u32, String> {
    s.trim().parse::<u32>().map_err(|_| {
        format!(
            "`{}` is not a whole number of KiB",
            vesaray::scene::quote::quote(s)
        )
    })
}

/// Checks `--features`: a list [`parse_features`] accepts (kept as
/// text, parsed again by [`SceneArgs::load`]).
pub fn parse_feature_list(s: &str) -> Result<String, String> {
    parse_features(s.split(','))
        .map(|_| s.to_string())
        .map_err(|e| e.to_string())
}

/// A list of small numbers (0 to 255) as its help writes it: `0,3,7,15`
/// (spaces are taken as commas too, so `"0 3 7 15"` is the same list).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ByteList(pub Vec<u8>);

/// Parses a [`ByteList`].
pub fn parse_byte_list(s: &str) -> Result<ByteList, String> {
    let items: Vec<&str> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .collect();
    if items.is_empty() {
        return Err("the list is empty; write it as 0,3,7,15".into());
    }
    items
        .iter()
        .map(|w| {
            w.parse::<u8>().map_err(|_| {
                format!(
                    "`{}` is not a whole number from 0 to 255; write the list as 0,3,7,15",
                    vesaray::scene::quote::quote(w)
                )
            })
        })
        .collect::<Result<Vec<u8>, String>>()
        .map(ByteList)
}

/// The longest time an option may give, in seconds (a day).
pub const MAX_SECONDS: f64 = 86_400.0;

/// Parses a number of seconds, 0 to [`MAX_SECONDS`] (so never infinite,
/// NaN, negative or beyond what a `Duration` holds).
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (0.0..=MAX_SECONDS).contains(&v) => Ok(v),
        _ => Err(format!(
            "`{s}` is not a number of seconds between 0 and {MAX_SECONDS}"
        )),
    }
}

/// A failure: the message for stderr and the exit status.
pub struct Failure {
    /// The message, printed after `vesaray: `.
    pub message: String,
    /// The exit status.
    pub code: u8,
    /// Whether this is a usage error: the command line itself is wrong,
    /// reported by clap with the command's usage line (exit status 2).
    pub usage: bool,
}

impl Failure {
    /// A wrong command line that clap's parser could not tell (the
    /// number of positional arguments): reported as clap reports its own
    /// errors, with the usage line, exit status 2.
    pub fn usage(message: impl ToString) -> Failure {
        Failure {
            message: message.to_string(),
            code: 2,
            usage: true,
        }
    }

    /// A failure with exit status `code`.
    pub fn with_code(code: u8, message: impl ToString) -> Failure {
        Failure {
            message: message.to_string(),
            code,
            usage: false,
        }
    }

    /// Any other failure (I/O, output files): exit status 1.
    pub fn io(message: impl ToString) -> Failure {
        Failure {
            message: message.to_string(),
            code: 1,
            usage: false,
        }
    }

    /// Bad input: exit status 2.
    pub fn input(message: impl ToString) -> Failure {
        Failure {
            message: message.to_string(),
            code: 2,
            usage: false,
        }
    }

    /// The end of a command that has nothing more to say and is not an
    /// error (its standard output was closed by the reader): no message,
    /// exit status 0.
    pub fn quiet() -> Failure {
        Failure {
            message: String::new(),
            code: 0,
            usage: false,
        }
    }

    /// Whether this is [`Failure::quiet`]: nothing to print.
    pub fn is_quiet(&self) -> bool {
        self.message.is_empty()
    }
}

/// The one rule from a library error to a [`Failure`]: its message, and
/// the exit status its type gives it (2 bad input, 1 I/O).
macro_rules! failure_from {
    ($($error:ty => $code:expr;)*) => {$(
        impl From<$error> for Failure {
            fn from(e: $error) -> Failure {
                let code: fn(&$error) -> u8 = $code;
                Failure {
                    code: code(&e),
                    message: e.to_string(),
                    usage: false,
                }
            }
        }
    )*};
}

/// 2 for bad input, 1 for I/O.
fn input_or_io(bad_input: bool) -> u8 {
    if bad_input {
        2
    } else {
        1
    }
}

failure_from! {
    vesaray::run::output::PlanError => |e| e.exit_code();
    vesaray::run::render::RenderError => |e| e.exit_code() as u8;
    vesaray::study::inspect::InspectError => |e| e.exit_code() as u8;
    vesaray::live::record::RecordError => |e| input_or_io(e.is_bad_input());
    vesaray::live::moment::MomentError => |e| input_or_io(e.is_bad_input());
    vesaray::scene::SceneError => |e| input_or_io(!matches!(e, vesaray::scene::SceneError::Io { .. }));
}

impl SceneArgs {
    /// The plan of a run that reads this scene file (if one is named).
    pub fn plan(&self) -> vesaray::run::output::Plan {
        let mut plan = vesaray::run::output::Plan::new();
        if let Some(path) = &self.scene {
            plan.input("the scene file", path);
        }
        plan
    }

    /// The scene with the command-line overrides applied.
    pub fn load(&self) -> Result<Scene, Failure> {
        let mut scene = match &self.scene {
            Some(path) => Scene::load(path).map_err(Failure::from)?,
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

impl SceneArgs {
    /// Checks that `card` can hold the mode of `scene` (which
    /// [`SceneArgs::load`] gave) before the run: the error names the
    /// scene, where the mode comes from and `--vram-kib`.
    pub fn check_card(&self, scene: &Scene, card: &CardConfig) -> Result<(), Failure> {
        let Some(mode) = scene.render.vesa_mode() else {
            return Ok(());
        };
        if mode.fits(card.vram_bytes()) {
            return Ok(());
        }
        let name = match &self.scene {
            Some(path) => quote_path(path),
            None => "Figure 1, the built-in scene".to_string(),
        };
        let origin = match (self.mode, &self.scene) {
            (Some(_), _) => format!("--mode {:#x}", mode.number),
            (None, Some(_)) => format!("mode {:#x} in [render]", mode.number),
            (None, None) => format!("mode {:#x}", mode.number),
        };
        // RAY's own words for it, as VESA_SetMode would fail.
        let error = SetModeError {
            mode: mode.number,
            width: mode.width,
            height: mode.height,
            reason: SetModeReason::NoMemory {
                have_kib: card.vram_kib,
                need_bytes: mode.page_bytes(),
            },
        };
        // RAY's modes are packed (256 colours): one page is all they need.
        let least_kib = mode.page_bytes().div_ceil(64 * 1024) * 64;
        Err(Failure::input(format!(
            "{name} ({origin}): {error}; the card is --vram-kib {}: use --vram-kib {least_kib} or more, or a smaller --mode",
            card.vram_kib,
        )))
    }
}

impl CardArgs {
    /// The card configuration.
    pub fn config(&self) -> Result<CardConfig, Failure> {
        CardConfig::new(self.vram_kib, self.granularity).map_err(Failure::input)
    }
}
