//! `vesaray bios-script`: runs a BIOS script (docs/bios-script.md) on the
//! card model and writes its result file, or prints each op with its
//! result.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::args::{CardArgs, Failure};
use vesaray::output::PendingFile;
use vesaray::vesa::script::{Op, Script};
use vesaray::vesa::Machine;

#[derive(Args, Debug)]
#[command(group = clap::ArgGroup::new("output").required(true).multiple(true))]
pub struct BiosScriptArgs {
    /// The script: 12-byte records, the last with op 0.
    script: PathBuf,
    /// Write the result file here (whole or not at all).
    #[arg(long, value_name = "RESULT", group = "output")]
    out: Option<PathBuf>,
    /// Print each op with its result, one per line.
    #[arg(long, group = "output")]
    text: bool,
    #[command(flatten)]
    card: CardArgs,
}

/// One line of `--text`: the record number, the op, its result.
fn text_line(record: usize, op: &Op, result: &[u8]) -> String {
    let mut line = format!("{record}: {op}");
    match op {
        Op::Int10 { .. } => {
            let reg = |i: usize| u16::from_le_bytes([result[2 * i], result[2 * i + 1]]);
            let _ = write!(
                line,
                " -> ax={:04X} bx={:04X} cx={:04X} dx={:04X}",
                reg(0),
                reg(1),
                reg(2),
                reg(3)
            );
            if result.len() > 8 {
                line.push_str(" buffer=");
                for b in &result[8..] {
                    let _ = write!(line, "{b:02X}");
                }
            }
        }
        Op::Sum { .. } => {
            let sum = u32::from_le_bytes([result[0], result[1], result[2], result[3]]);
            let _ = write!(line, " -> {sum}");
        }
        Op::InByte { .. } | Op::ReadByte { .. } => {
            let _ = write!(line, " -> {:02X}", result[0]);
        }
        _ => {}
    }
    line
}

/// Runs `vesaray bios-script`.
pub fn run(args: &BiosScriptArgs) -> Result<(), Failure> {
    let config = args.card.config()?;
    let bytes = std::fs::read(&args.script)
        .map_err(|e| Failure::io(format!("{}: {e}", args.script.display())))?;
    let script = Script::parse(&bytes)
        .map_err(|e| Failure::input(format!("{}: {e}", args.script.display())))?;
    let out = args
        .out
        .as_deref()
        .map(PendingFile::create)
        .transpose()
        .map_err(Failure::io)?;
    let mut machine = Machine::new(config);
    let result = script.run(&mut machine);
    if args.text {
        let mut text = String::new();
        for step in script.steps() {
            text.push_str(&text_line(step.record, &step.op, &result[step.range]));
            text.push('\n');
        }
        let mut stdout = std::io::stdout().lock();
        match stdout
            .write_all(text.as_bytes())
            .and_then(|()| stdout.flush())
        {
            // A reader that stopped early (`| head`) is not a failure.
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                return Err(Failure::io(format!("standard output: {e}")));
            }
            _ => {}
        }
    }
    if let Some(file) = out {
        file.write_all_and_commit(&result).map_err(Failure::io)?;
    }
    Ok(())
}
