//! `vesaray`: the command line. Thin: it parses arguments, calls the
//! library, and maps errors to exit statuses (2 bad input, 1 I/O).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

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
    Render(cli::render::RenderArgs),
    /// Run time against error: each path (faithful, fast, robust, f64) on
    /// each scene, timed in-process, its image compared with the f64 image.
    Bench(cli::bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        None => cli::render::run_default(),
        Some(Command::Render(args)) => cli::render::run(args),
        Some(Command::Bench(args)) => cli::bench::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("vesaray: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
