//! `vesaray testcard`: a test card in any of the eight modes, drawn
//! through BIOS calls and ports, and what the screen shows.

use std::path::PathBuf;

use clap::Args;

use super::args::{CardArgs, Failure};
use super::stdout::print_line;
use vesaray::run::output::Plan;
use vesaray::run::render::write_png;
use vesaray::study::testcard::draw;
use vesaray::vesa::screen::frame;
use vesaray::vesa::{Machine, VesaMode};

#[derive(Args, Debug)]
pub struct TestcardArgs {
    /// VESA mode 0x100 to 0x107 (hex or decimal), 16-colour ones included.
    #[arg(long, value_parser = parse_any_mode)]
    mode: u16,
    /// Write what the screen shows as PNG.
    #[arg(long, value_name = "FILE")]
    screen_png: Option<PathBuf>,
    #[command(flatten)]
    card: CardArgs,
}

/// Parses a mode number, hex (`0x102`) or decimal: any of 0x100-0x107.
fn parse_any_mode(s: &str) -> Result<u16, String> {
    let t = s.trim();
    let value = match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        Some(hex) => u16::from_str_radix(hex, 16),
        None => t.parse::<u16>(),
    }
    .map_err(|_| format!("`{s}` is not a mode number (e.g. 0x102)"))?;
    match VesaMode::find(value) {
        Some(m) if m.number == value => Ok(value),
        _ => Err(format!("{value:#x} is not a VESA mode 0x100-0x107")),
    }
}

/// Runs `vesaray testcard`.
pub fn run(args: &TestcardArgs) -> Result<(), Failure> {
    let config = args.card.config()?;
    let mut plan = Plan::new();
    if let Some(path) = &args.screen_png {
        plan.output("--screen-png", path);
    }
    let png = plan.open()?.take("--screen-png");
    let mut machine = Machine::new(config);
    let drawn = draw(&mut machine, args.mode).map_err(Failure::input)?;
    let m = drawn.mode;
    if let Some(file) = png {
        let f = frame(&machine.card);
        write_png(file, &f.to_rgb(), f.width as u32, f.height as u32).map_err(Failure::io)?;
    }
    // After the PNG: a closed standard output must not lose the file.
    print_line(&format!(
        "Test card in mode {:#x} ({}x{}, {} colours): {} window {}",
        m.number,
        m.width,
        m.height,
        m.colors(),
        drawn.window_moves,
        if drawn.window_moves == 1 {
            "move"
        } else {
            "moves"
        }
    ))
}
