//! `vesaray testcard`: a test card in any of the eight modes, drawn
//! through BIOS calls and ports, and what the screen shows.

use std::path::PathBuf;

use clap::Args;

use super::args::{CardArgs, Failure};
use super::stdout::Report;
use std::io::Write;
use vesaray::run::notice::note;

use vesaray::run::output::{commit_all, Plan};
use vesaray::run::render::encode_png;
use vesaray::study::testcard::draw;
use vesaray::vesa::mode_number::parse_mode_number;
use vesaray::vesa::modes::MemoryModel;
use vesaray::vesa::screen::frame;
use vesaray::vesa::{Card, Machine, VesaMode};

#[derive(Args, Debug)]
pub struct TestcardArgs {
    /// VESA mode 0x100 to 0x107 (also written 102h, or 258 in decimal),
    /// 16-colour ones included.
    #[arg(long, value_parser = super::hints::any_mode(parse_any_mode), hide_possible_values = true)]
    mode: u16,
    /// Write what the screen shows as PNG.
    #[arg(long, value_name = "FILE")]
    screen_png: Option<PathBuf>,
    /// Write video memory from offset 0: YResolution rows of
    /// BytesPerScanLine bytes (packed modes, as `render --vram`); in the
    /// 16-colour planar modes, planes 0 to 3 one after another, each of
    /// YResolution rows of BytesPerScanLine bytes.
    #[arg(long, value_name = "FILE")]
    vram: Option<PathBuf>,
    /// Write the DAC at the end (768 bytes of 6-bit R, G, B, as `render
    /// --dac`).
    #[arg(long, value_name = "FILE")]
    dac: Option<PathBuf>,
    #[command(flatten)]
    card: CardArgs,
}

/// Parses `--mode`: any of 0x100-0x107, as `0x102`, `102h` or `258`
/// ([`parse_mode_number`]).
fn parse_any_mode(s: &str) -> Result<u16, String> {
    parse_mode_number(s)
        .map(|m| m.number)
        .map_err(|e| e.to_string())
}

/// Video memory of `mode` from offset 0, `YResolution` rows of
/// `BytesPerScanLine` bytes, plane after plane in the planar modes.
fn video_memory(card: &Card, mode: VesaMode) -> Vec<u8> {
    let page = mode.bytes_per_scan_line() as usize * mode.height as usize;
    match mode.model {
        MemoryModel::Planar => (0..4)
            .flat_map(|plane| (0..page as u32).map(move |a| card.plane_byte(plane, a)))
            .collect(),
        _ => {
            let mut bytes = card.vram[..page.min(card.vram.len())].to_vec();
            bytes.resize(page, 0);
            bytes
        }
    }
}

/// Runs `vesaray testcard`.
pub fn run(args: &TestcardArgs) -> Result<(), Failure> {
    let config = args.card.config()?;
    let mut plan = Plan::new();
    if let Some(path) = &args.screen_png {
        plan.output("--screen-png", path);
    }
    if let Some(path) = &args.vram {
        plan.output("--vram", path);
    }
    if let Some(path) = &args.dac {
        plan.output("--dac", path);
    }
    let outputs = [&args.screen_png, &args.vram, &args.dac];
    let report = Report::new(outputs.into_iter().flatten().map(|p| p.as_path()));
    let mut files = plan.open()?;
    let mut png = files.take("--screen-png");
    let mut vram = files.take("--vram");
    let mut dac = files.take("--dac");
    let mut machine = Machine::new(config);
    let drawn = draw(&mut machine, args.mode).map_err(Failure::input)?;
    let m = drawn.mode;
    if let Some(file) = png.as_mut() {
        let f = frame(&machine.card);
        encode_png(file, &f.to_rgb(), f.width as u32, f.height as u32).map_err(Failure::io)?;
    }
    if let Some(file) = vram.as_mut() {
        let bytes = video_memory(&machine.card, m);
        file.write_all(&bytes)
            .map_err(|e| Failure::io(file.error(e)))?;
    }
    if let Some(file) = dac.as_mut() {
        file.write_all(&machine.card.dac.to_bytes())
            .map_err(|e| Failure::io(file.error(e)))?;
    }
    // All the files or none.
    commit_all([png, vram, dac].into_iter().flatten()).map_err(Failure::io)?;
    // After the PNG: a closed standard output must not lose the file.
    report.print_line(&format!(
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
    ))?;
    // After standard output, as `render`: a closed pipe ends the run quietly.
    if outputs.iter().all(|o| o.is_none()) {
        note("wrote no file; name one with --screen-png FILE, --vram FILE or --dac FILE");
    }
    Ok(())
}
