//! `vesaray bios-script`: the result file, `--text`, and errors that name
//! the file and the record.

use std::path::PathBuf;
use std::process::{Command, Output};

use vesaray::vesa::script::{Op, Script};
use vesaray::vesa::{CardConfig, Machine};

fn scratch(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-bios-script-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn vesaray(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .arg("bios-script")
        .args(args)
        .output()
        .unwrap()
}

fn sample() -> Script {
    Script {
        ops: vec![
            Op::Int10 {
                ax: 0x4F02,
                bx: 0x102,
                cx: 0,
                dx: 0,
                di: 0,
                dump: 0,
            },
            Op::OutWord {
                port: 0x3C4,
                value: 0x0402,
            },
            Op::WriteByte {
                segment: 0xA000,
                offset: 3,
                value: 0xF0,
            },
            Op::OutWord {
                port: 0x3CE,
                value: 0x0204,
            },
            Op::ReadByte {
                segment: 0xA000,
                offset: 3,
            },
            Op::Sum {
                segment: 0xA000,
                offset: 0,
                count: 8,
            },
            Op::Int10 {
                ax: 0x4F01,
                bx: 0,
                cx: 0x105,
                dx: 0,
                di: 0,
                dump: 1,
            },
        ],
    }
}

#[test]
fn writes_the_result_the_library_computes_and_prints_each_op() {
    let dir = scratch("ok");
    let script = dir.join("s.bin");
    std::fs::write(&script, sample().to_bytes()).unwrap();
    let result = dir.join("r.bin");
    let out = vesaray(&[script.as_os_str(), "--out".as_ref(), result.as_os_str()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let expected = sample().run(&mut Machine::new(CardConfig::default()));
    let written = std::fs::read(&result).unwrap();
    assert_eq!(written, expected);
    // Plane 2 got F0h through the map mask, read back with read map 2.
    assert_eq!(written[8], 0xF0);
    let text = vesaray(&[script.as_os_str(), "--text".as_ref()]);
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 7);
    assert_eq!(lines[4], "5: read A000:0003 -> F0");
    assert_eq!(lines[5], "6: sum A000:0000 count=8 -> 240");
    assert!(lines[6]
        .starts_with("7: int10 ax=4F01 bx=0000 cx=0105 dx=0000 di=0000 dump=256 -> ax=004F"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scripts_name_the_file_and_record_and_leave_no_result() {
    let dir = scratch("bad");
    let result = dir.join("r.bin");
    let mut unknown = sample().to_bytes();
    unknown[12 * 3] = 9;
    let mut truncated = sample().to_bytes();
    truncated.truncate(12 * 2 + 5);
    for (name, bytes, message) in [
        (
            "unknown.bin",
            unknown,
            "unknown.bin: record 4: unknown op 9",
        ),
        (
            "truncated.bin",
            truncated,
            "truncated.bin: record 3: truncated (5 of 12 bytes)",
        ),
    ] {
        let script = dir.join(name);
        std::fs::write(&script, bytes).unwrap();
        let out = vesaray(&[script.as_os_str(), "--out".as_ref(), result.as_os_str()]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{err}");
        assert!(!result.exists());
    }
    let missing = dir.join("missing.bin");
    let out = vesaray(&[missing.as_os_str(), "--text".as_ref()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.bin"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_result_onto_the_script_or_an_endless_script_is_refused() {
    let dir = scratch("refused");
    let script = dir.join("s.bin");
    let bytes = sample().to_bytes();
    std::fs::write(&script, &bytes).unwrap();
    // The result file named as the script: exit 2, the script untouched.
    let alias = dir.join(".").join("s.bin");
    let out = vesaray(&[script.as_os_str(), "--out".as_ref(), alias.as_os_str()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--out") && err.contains("the script"), "{err}");
    assert_eq!(std::fs::read(&script).unwrap(), bytes);
    // An endless device is refused at the limit, not read for ever.
    let result = dir.join("r.bin");
    let out = vesaray(&["/dev/zero".as_ref(), "--out".as_ref(), result.as_os_str()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/dev/zero: larger than 1048576 bytes"),
        "{err}"
    );
    assert!(!result.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `fixtures/bios/NAME`.
fn bios_fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/bios")
        .join(name)
}

#[test]
fn compare_applies_the_documented_rows() {
    // DOSBox's stored result of the VBE info script differs only where
    // rows of docs/bios-conformance.md allow it: each differing record is
    // named with its row, and the exit status is 0.
    let script = bios_fixture("vbe-modes.bin");
    let dosbox = bios_fixture("vbe-modes.dosbox.bin");
    let o = vesaray(&[script.as_os_str(), "--compare".as_ref(), dosbox.as_os_str()]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{}{out}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains("allowed by row 10 (reads at B0000h-BFFFFh in VESA modes)"),
        "{out}"
    );
    assert!(!out.contains("allowed by no row"), "{out}");
    assert!(out.lines().any(|l| l.starts_with("record ")), "{out}");
    assert!(out.contains("not allowed: 0"), "{out}");
}

#[test]
fn compare_fails_on_a_difference_no_row_allows() {
    let dir = scratch("compare");
    let script = bios_fixture("vbe-modes.bin");
    let mut result = std::fs::read(bios_fixture("vbe-modes.dosbox.bin")).unwrap();
    // The first record's AX: a failed call where DOSBox succeeded.
    let parsed = Script::parse(&std::fs::read(&script).unwrap()).unwrap();
    let first = parsed
        .steps()
        .into_iter()
        .find(|s| matches!(s.op, Op::Int10 { .. }))
        .unwrap();
    result[first.range.start + 1] ^= 0x01;
    let bad = dir.join("bad.bin");
    std::fs::write(&bad, &result).unwrap();
    let o = vesaray(&[script.as_os_str(), "--compare".as_ref(), bad.as_os_str()]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}{out}");
    assert!(
        out.contains(&format!("record {}: ", first.record))
            && out.contains("allowed by no row: +0x1"),
        "{out}"
    );
    assert!(err.contains("bad.bin: 1 records differ"), "{err}");
    // A result of another script: its length says so.
    std::fs::write(&bad, &result[..10]).unwrap();
    let o = vesaray(&[script.as_os_str(), "--compare".as_ref(), bad.as_os_str()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a result of this script"));
    std::fs::remove_dir_all(dir).unwrap();
}
