//! The card model against DOSBox 0.74 (`machine=vesa_oldvbe`, 2 MiB of
//! video memory, 64 KiB granularity): every script of `fixtures/bios/` is
//! run on the model and its result compared byte for byte with DOSBox's,
//! stored as `NAME.dosbox.bin` (tools/dos/make-fixtures.sh). Where DOSBox
//! and nasm are installed the scripts are also run on DOSBox again
//! (tools/dos/run-dosbox.sh) and the fresh results compared with the
//! stored ones; `VESARAY_REQUIRE_DOSBOX=1` (as `.ci/run` sets) makes their
//! absence a failure instead of a skip.
//!
//! The bytes allowed to differ are exactly the rows of the table in
//! docs/bios-conformance.md (3DAh's timing bits among them):
//! `vesaray::vesa::script::conformance` has that table in code, shared
//! with `vesaray bios-script --compare`.

use std::path::{Path, PathBuf};
use std::process::Command;

use vesaray::vesa::script::conformance::{self, Comparison, Row};
use vesaray::vesa::script::{Op, Script};
use vesaray::vesa::{CardConfig, Machine};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bios")
}

/// (name, script bytes) of every script in fixtures/bios/, sorted.
fn scripts() -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(fixtures())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_name()?.to_str()?.to_string();
            let stem = name.strip_suffix(".bin")?;
            (!stem.ends_with(".dosbox")).then(|| (stem.to_string(), std::fs::read(&p).unwrap()))
        })
        .collect();
    v.sort();
    v
}

/// The card DOSBox 0.74 emulates for VBE: an S3 Trio64 with 2 MiB and
/// one 64 KiB window.
fn dosbox_machine() -> Machine {
    Machine::new(CardConfig::new(2048, 64).unwrap())
}

/// Runs `script` on the model and compares its result with `dosbox`
/// byte by byte, allowing the documented differences
/// ([`vesaray::vesa::script::conformance`], which `bios-script --compare`
/// applies too); returns the rows that allowed a difference and a
/// description of every other one.
fn compare(name: &str, script: &Script, dosbox: &[u8]) -> (Vec<Row>, Vec<String>) {
    let records = match conformance::compare(script, dosbox_machine(), dosbox) {
        Comparison::Length { model, other } => {
            return (
                Vec::new(),
                vec![format!(
                    "{name}: result of {model} bytes on the model, {other} on DOSBox"
                )],
            )
        }
        Comparison::Records(records) => records,
    };
    let mut used = Vec::new();
    let mut bad = Vec::new();
    for r in &records {
        used.extend(r.rows());
        let diffs: Vec<String> = r.undocumented().map(|b| b.describe("DOSBox")).collect();
        if !diffs.is_empty() {
            bad.push(format!(
                "{name} record {} ({}): {}",
                r.record,
                r.op,
                diffs.join(", ")
            ));
        }
    }
    (used, bad)
}

#[test]
fn the_model_matches_the_stored_dosbox_results() {
    let mut bad = Vec::new();
    let mut used = Vec::new();
    let all = scripts();
    assert!(all.len() >= 6, "fixtures/bios/ holds {} scripts", all.len());
    for (name, bytes) in &all {
        let script = Script::parse(bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        let dosbox = std::fs::read(fixtures().join(format!("{name}.dosbox.bin")))
            .unwrap_or_else(|e| panic!("{name}.dosbox.bin: {e}"));
        let (rows, diffs) = compare(name, &script, &dosbox);
        used.extend(rows);
        bad.extend(diffs);
    }
    used.sort();
    used.dedup();
    eprintln!("documented differences seen: {used:?}");
    assert!(
        bad.is_empty(),
        "{} undocumented differences:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

fn installed(program: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {program}"))
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn dosbox_today_gives_the_stored_results() {
    let missing: Vec<&str> = ["dosbox", "nasm"]
        .into_iter()
        .filter(|p| !installed(p))
        .collect();
    if !missing.is_empty() {
        if std::env::var_os("VESARAY_REQUIRE_DOSBOX").is_some_and(|v| v == "1") {
            panic!("{missing:?} not installed (VESARAY_REQUIRE_DOSBOX=1)");
        }
        eprintln!("skipped: {missing:?} not installed");
        return;
    }
    let dir = tempfile_dir();
    let mut args = Vec::new();
    let all = scripts();
    for (name, _) in &all {
        args.push(fixtures().join(format!("{name}.bin")));
        args.push(dir.join(format!("{name}.dosbox.bin")));
    }
    let runner = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/dos/run-dosbox.sh");
    let out = Command::new(&runner).args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "run-dosbox.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut bad = Vec::new();
    for (name, bytes) in &all {
        let script = Script::parse(bytes).unwrap();
        let fresh = std::fs::read(dir.join(format!("{name}.dosbox.bin"))).unwrap();
        let stored = std::fs::read(fixtures().join(format!("{name}.dosbox.bin"))).unwrap();
        if fresh.len() != stored.len() {
            bad.push(format!(
                "{name}: {} bytes, stored {}",
                fresh.len(),
                stored.len()
            ));
            continue;
        }
        for step in script.steps() {
            // 3DAh's timing bits change from run to run (row 18).
            let timing = if step.op == (Op::InByte { port: 0x3DA }) {
                0x09
            } else {
                0
            };
            for at in step.range.clone() {
                if (fresh[at] ^ stored[at]) & !timing != 0 {
                    bad.push(format!(
                        "{name} record {} ({}): {:02X}, stored {:02X}",
                        step.record, step.op, fresh[at], stored[at]
                    ));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "DOSBox's results differ from fixtures/bios/:\n{}",
        bad.join("\n")
    );
    // VBESCRPT rejects what Script::parse rejects, naming the record, and
    // leaves no result.
    let bad = dir.join("bad.bin");
    let mut bytes = Script {
        ops: vec![Op::InByte { port: 0x3C8 }; 2],
    }
    .to_bytes();
    bytes[24] = 9;
    std::fs::write(&bad, &bytes).unwrap();
    assert_eq!(
        Script::parse(&bytes).unwrap_err().to_string(),
        "record 3: unknown op 9"
    );
    let result = dir.join("bad.result");
    let out = Command::new(&runner)
        .arg(&bad)
        .arg(&result)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("VBESCRPT: record 3: unknown op"), "{err}");
    assert!(!result.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fresh scratch directory.
fn tempfile_dir() -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-bios-conformance-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
