//! `vesaray`: the command line. Thin: it parses arguments, calls the
//! library, and maps errors to exit statuses (2 bad input, 1 I/O).

// A panic is never an answer to input: an unwrap or expect outside the
// tests is denied, or carries an `#[allow]` with the reason it cannot fail.
#![deny(clippy::unwrap_used, clippy::expect_used)]

use std::process::ExitCode;
use vesaray::run::notice::note;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

mod cli;

/// RAY (Dr. Dobb's Journal, 1994), faithfully: the ray tracer, its
/// associative palette and TARGA files, on an emulated VESA Super VGA card.
///
/// With no command, traces Figure 1 of the article in a window, as RAY1.EXE
/// did on a 486DX-33; without a display, renders it to `ray1.tga` in the
/// current directory and says so.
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
    Render(cli::render::RenderArgs),
    /// Watch RAY trace a scene on the emulated screen, in a window, as it
    /// does without a file name: rows as they are written, through the DAC
    /// as it is at that moment; then beep, a key, the palette, a key, and
    /// back to text mode.
    ///
    /// Any key goes on at a key wait, Space included; the keys are listed
    /// below. Without a display, use `vesaray render`.
    #[command(after_help = vesaray::live::play::key_table_text())]
    Play(cli::play::PlayArgs),
    /// Play back a recording made with `vesaray play --record FILE`, in the
    /// window or (with --screen-png) headless.
    #[command(after_help = vesaray::live::play::key_table_text())]
    Replay(cli::replay::ReplayArgs),
    /// The emulated VESA BIOS's mode table, as 4F00h and 4F01h report it.
    Modes(cli::modes::ModesArgs),
    /// Draw a test card (a bar per colour, a grid, a frame) in any of the
    /// eight modes through BIOS calls and ports, and write the screen.
    Testcard(cli::testcard::TestcardArgs),
    /// The story of one pixel: its ray tree step by step (intersection
    /// tests, shadow rays, Diff, Spec, reflections), then the associative
    /// palette's decision, the screen byte and the TGA bytes.
    ///
    /// X and Y are screen coordinates (origin top-left, as in video
    /// memory); several X Y pairs inspect several pixels of one run. The
    /// whole scene is traced first (on the fast path), as `render` does,
    /// because the palette's state depends on every pixel before this one.
    Inspect(cli::inspect::InspectArgs),
    /// The associative palette against modern quantisers on the same
    /// true-colour picture: a sweep of Spread, Search, A and A0, NeuQuant,
    /// Wu and a fixed 6x6x6 cube; PSNR, mean CIEDE2000, colours, black
    /// pixels, run time, and a contact sheet.
    Palette(cli::palette::PaletteArgs),
    /// Run time against error: each path (plain, fast, robust, f64) on
    /// each scene, timed in-process, its image compared with the f64 image.
    Bench(cli::bench::BenchArgs),
    /// Run a BIOS script (docs/bios-script.md) on the card model.
    BiosScript(cli::bios_script::BiosScriptArgs),
    /// How long RAY takes on a 486DX-33 and a 486SX-25 for a scene, as the
    /// cost model estimates it (the estimate of `play`'s title bar),
    /// without a display.
    Estimate(cli::estimate::EstimateArgs),
    /// The shell completion script for bash, zsh or fish, on standard
    /// output (e.g. `vesaray completions bash > ~/.local/share/bash-completion/completions/vesaray`).
    Completions(cli::docs::CompletionsArgs),
    /// The man pages (roff): one on standard output (e.g. `vesaray man |
    /// man -l -`), or with --dir DIR all of them, `vesaray.1` and one per
    /// command (`vesaray-render.1`, ...).
    Man(cli::man::ManArgs),
}

/// The command line as clap sees it, with the help that differs between
/// commands sharing an option: `replay --speed` paces a recording (it
/// traces nothing) and, unlike `play`, has a `--gif`.
fn command() -> clap::Command {
    Cli::command().mut_subcommand("replay", |c| {
        c.mut_arg("speed", |a| {
            a.help(
                "Pace: instant (no waiting), 486dx33, 486sx25, or Nx (N times the 486DX-33 \
                 estimate, e.g. 4x). Default: 486dx33 in the window, 20x in a --gif",
            )
        })
    })
}

/// The command line, parsed; or, for `--help`, `--version`, `help` and
/// every usage error, what clap has to say and the exit status. The help
/// and the version are data on standard output, written as every
/// command's output is (`cli::stdout`): a full stdout is exit status 1.
fn parse() -> Result<(Cli, clap::ArgMatches), ExitCode> {
    let parsed = command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    parsed.map_err(|e| {
        if e.use_stderr() {
            // A usage error (exit 2); a message that cannot be written is
            // dropped, as every message is (`note`).
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
        let rendered = e.render();
        let text = if std::io::IsTerminal::is_terminal(&std::io::stdout()) {
            rendered.ansi().to_string()
        } else {
            rendered.to_string()
        };
        match cli::stdout::print(&text) {
            Ok(()) => ExitCode::SUCCESS,
            Err(f) if f.is_quiet() => ExitCode::SUCCESS,
            Err(f) => {
                note(&f.message);
                ExitCode::from(f.code)
            }
        }
    })
}

fn main() -> ExitCode {
    let (cli, matches) = match parse() {
        Ok(parsed) => parsed,
        Err(code) => return code,
    };
    let result = match &cli.command {
        None => cli::play::run_default(),
        Some(Command::Render(args)) => cli::render::run(args),
        Some(Command::Play(args)) => cli::play::run(args),
        Some(Command::Replay(args)) => cli::replay::run(args),
        Some(Command::Modes(args)) => cli::modes::run(args),
        Some(Command::Testcard(args)) => cli::testcard::run(args),
        Some(Command::Inspect(args)) => cli::inspect::run(args),
        Some(Command::Palette(args)) => cli::palette::run(args),
        Some(Command::Bench(args)) => cli::bench::run(args),
        Some(Command::BiosScript(args)) => cli::bios_script::run(args),
        Some(Command::Estimate(args)) => cli::estimate::run(args),
        Some(Command::Completions(args)) => cli::docs::completions(args, command()),
        Some(Command::Man(args)) => cli::man::man(args, command()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) if f.usage => {
            // As clap reports its own errors: the message, the command's
            // usage line, `--help`, exit status 2.
            let mut command = command();
            command.build();
            let mut command = match matches.subcommand_name() {
                Some(name) => command.find_subcommand(name).cloned().unwrap_or(command),
                None => command,
            };
            command
                .error(clap::error::ErrorKind::WrongNumberOfValues, f.message)
                .exit()
        }
        Err(f) => {
            if !f.is_quiet() {
                note(&f.message);
            }
            ExitCode::from(f.code)
        }
    }
}
