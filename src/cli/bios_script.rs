//! `vesaray bios-script`: runs a BIOS script (docs/bios-script.md) on the
//! card model and writes its result file, or prints each op with its
//! result.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vesaray::scene::quote::quote_path;

use clap::Args;

use super::args::{CardArgs, Failure};
use super::stdout::Report;
use vesaray::input::{read_at_most, InputError};
use vesaray::run::output::Plan;
use vesaray::vesa::script::conformance::{self, Comparison, Row};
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
    /// Compare the model's result with RESULT (from DOSBox or a real
    /// machine), record by record, allowing exactly the documented rows of
    /// docs/bios-conformance.md; names each differing record and the row
    /// that allows it. Exit status 1 on a difference no row allows.
    #[arg(long, value_name = "RESULT", group = "output")]
    compare: Option<PathBuf>,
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

/// Reads the result to compare: at most one byte more than the model's
/// result (`len`), which is enough to tell that the lengths differ.
fn read_result(path: &Path, len: usize) -> Result<Vec<u8>, Failure> {
    match read_at_most(path, len as u64 + 1) {
        Ok(bytes) => Ok(bytes),
        Err(InputError::Io(e)) => Err(Failure::io(format!("{}: {e}", quote_path(path)))),
        Err(InputError::TooLarge) => Err(Failure::io(format!(
            "{}: longer than the model's result of {len} bytes: not a result of this script",
            quote_path(path)
        ))),
    }
}

/// `--compare`: prints each differing record of `other` (the result file
/// `path`) against the model's, with the rows that allow it, and fails
/// (exit status 1) when a difference is allowed by no row.
fn compare(
    script: &Script,
    machine: Machine,
    path: &Path,
    other: &[u8],
    report: Report,
) -> Result<(), Failure> {
    let name = quote_path(path);
    let records = match conformance::compare(script, machine, other) {
        Comparison::Length { model, other } => {
            return Err(Failure::io(format!(
                "{name}: {other} bytes, but the model's result of this script has {model}: not a result of this script"
            )))
        }
        Comparison::Records(records) => records,
    };
    let mut text = String::new();
    let mut bad = 0;
    let mut rows = Vec::new();
    for r in &records {
        let who = name.to_string();
        let undocumented: Vec<String> = r.undocumented().map(|b| b.describe(&who)).collect();
        let allowed = r.rows();
        rows.extend(allowed.iter().copied());
        let _ = write!(text, "record {}: {}:", r.record, r.op);
        if !allowed.is_empty() {
            let names: Vec<String> = allowed.iter().map(Row::to_string).collect();
            let _ = write!(text, " allowed by {}", names.join(", "));
        }
        if !undocumented.is_empty() {
            bad += 1;
            let sep = if allowed.is_empty() { "" } else { ";" };
            let _ = write!(text, "{sep} allowed by no row: {}", undocumented.join(", "));
        }
        text.push('\n');
    }
    rows.sort();
    rows.dedup();
    let used: Vec<String> = rows.iter().map(|r| r.number().to_string()).collect();
    let _ = writeln!(
        text,
        "{} of {} records differ; rows used: {}; not allowed: {bad}",
        records.len(),
        script.ops.len(),
        if used.is_empty() {
            "none".to_string()
        } else {
            used.join(", ")
        },
    );
    report.print(&text)?;
    if bad > 0 {
        return Err(Failure::io(format!(
            "{name}: {bad} records differ in ways no row of docs/bios-conformance.md allows"
        )));
    }
    Ok(())
}

/// Runs `vesaray bios-script`.
pub fn run(args: &BiosScriptArgs) -> Result<(), Failure> {
    let config = args.card.config()?;
    let mut plan = Plan::new();
    plan.input("the script", &args.script);
    if let Some(other) = &args.compare {
        plan.input("the result to compare", other);
    }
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
    let report = Report::new(args.out.as_deref());
    if let Some(other) = &args.compare {
        // Read after the script: both may not be standard input.
        let bytes = read_result(other, script.result_len())?;
        compare(&script, Machine::new(config), other, &bytes, report)?;
    }
    if args.text {
        let mut text = String::new();
        for step in script.steps() {
            text.push_str(&text_line(step.record, &step.op, &result[step.range]));
            text.push('\n');
        }
        // After the result file: a closed standard output must not lose it.
        report.print(&text)?;
    }
    Ok(())
}
