//! `vesaray bios-script`: runs a BIOS script (docs/bios-script.md) on the
//! card model and writes its result file, or prints each op with its
//! result.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vesaray::scene::quote::quote_path;

use clap::Args;

use super::args::{CardArgs, Failure};
use super::stdout::print;
use vesaray::input::{read_at_most, InputError};
use vesaray::run::output::Plan;
use vesaray::vesa::script::{Op, Script};
use vesaray::vesa::Machine;

#[derive(Args, Debug)]
#[command(group = clap::ArgGroup::new("output").required(true).multiple(true))]
pub struct BiosScriptArgs {
    /// The script: 12-byte records, the last with op 0 (at most 1 MiB).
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

/// The largest script read, in bytes (87,381 records): far more than a
/// conformance script needs, and it keeps the result file (at most 43
/// times the script) in memory bounded.
pub const MAX_SCRIPT_BYTES: u64 = 1 << 20;

/// Reads the script file, refusing one larger than [`MAX_SCRIPT_BYTES`]
/// (an endless device included) before it is held in memory.
fn read_script(path: &Path) -> Result<Vec<u8>, Failure> {
    read_at_most(path, MAX_SCRIPT_BYTES).map_err(|e| match e {
        InputError::Io(e) => Failure::io(format!("{}: {e}", quote_path(path))),
        InputError::TooLarge => Failure::input(format!(
            "{}: larger than {MAX_SCRIPT_BYTES} bytes, the most a script may have",
            quote_path(path)
        )),
    })
}

/// Runs `vesaray bios-script`.
pub fn run(args: &BiosScriptArgs) -> Result<(), Failure> {
    let config = args.card.config()?;
    let mut plan = Plan::new();
    plan.input("the script", &args.script);
    if let Some(out) = &args.out {
        plan.output("--out", out);
    }
    let bytes = read_script(&args.script)?;
    let script = Script::parse(&bytes)
        .map_err(|e| Failure::input(format!("{}: {e}", quote_path(&args.script))))?;
    let out = plan.open()?.take("--out");
    let mut machine = Machine::new(config);
    let result = script.run(&mut machine);
    if let Some(file) = out {
        file.write_all_and_commit(&result).map_err(Failure::io)?;
    }
    if args.text {
        let mut text = String::new();
        for step in script.steps() {
            text.push_str(&text_line(step.record, &step.op, &result[step.range]));
            text.push('\n');
        }
        // After the result file: a closed standard output must not lose it.
        print(&text)?;
    }
    Ok(())
}
