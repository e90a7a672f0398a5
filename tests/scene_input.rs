//! Bad input, read as an attacker would write it: scene files that never
//! end or are too large, that are not UTF-8, whose values hold control
//! characters or are 100,000 characters long; numeric options out of
//! range; a mode the card cannot hold. Each is exit status 2 with one
//! short line naming the file (or the option), never a panic.

#[allow(dead_code)]
mod common;

use std::fs;
use std::process::Output;
use std::time::{Duration, Instant};

use common::{bin, run, scratch, stderr};

/// The stated limit of a scene file (`--help` says 64 MiB).
const LIMIT: u64 = 64 * 1024 * 1024;

/// The one line of a failed run: exit status `code`, nothing on stdout,
/// no panic, one line on stderr.
fn failure(o: &Output, code: i32, what: &str) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    assert!(o.stdout.is_empty(), "{what}: printed {:?}", o.stdout);
    assert_eq!(err.lines().count(), 1, "{what}: one line: {err:?}");
    err
}

const HEAD: &str = "camera = [320, -150, 240]\nambient = [40, 40, 40]\n";

#[test]
fn help_states_the_scene_size_limit() {
    for command in ["render", "play", "inspect", "palette", "bench"] {
        let o = bin().args([command, "--help"]).output().unwrap();
        assert!(o.status.success());
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("64 MiB"), "{command} --help: {text}");
    }
}

#[test]
fn a_scene_over_the_limit_is_refused_without_reading_it_all() {
    let dir = scratch("large");
    // A sparse file one byte over the limit: refused before parsing.
    let big = dir.join("big.toml");
    fs::File::create(&big).unwrap().set_len(LIMIT + 1).unwrap();
    for command in ["render", "inspect", "palette", "bench", "play"] {
        let mut args = vec![command, "big.toml"];
        if command == "inspect" {
            args.extend(["1", "1"]);
        }
        let err = failure(&run(&dir, &args), 2, command);
        assert!(
            err.contains("big.toml") && err.contains("64 MiB"),
            "{command}: {err}"
        );
    }
    // Exactly at the limit: read (and rejected for what it holds).
    let edge = dir.join("edge.toml");
    fs::File::create(&edge).unwrap().set_len(LIMIT).unwrap();
    let err = failure(&run(&dir, &["render", "edge.toml"]), 2, "edge");
    assert!(err.contains("edge.toml:1:"), "{err}");
    assert!(!err.contains("64 MiB"), "{err}");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn endless_devices_stop_at_the_limit() {
    let dir = scratch("endless");
    for device in ["/dev/zero", "/dev/urandom"] {
        let start = Instant::now();
        let err = failure(&run(&dir, &["render", device]), 2, device);
        assert!(err.contains(device) && err.contains("64 MiB"), "{err}");
        // Not a speed assertion: an unbounded read never ends at all.
        assert!(start.elapsed() < Duration::from_secs(60), "{device}");
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_scene_that_is_not_utf8_names_line_and_column() {
    let dir = scratch("utf8");
    let mut bytes = HEAD.as_bytes().to_vec();
    bytes.extend_from_slice("[[light]]\nposition = [1, 2, 3] # é\ncolor = [1, ".as_bytes());
    bytes.push(0xFF);
    bytes.extend_from_slice(b", 1]\n");
    fs::write(dir.join("latin.toml"), &bytes).unwrap();
    let err = failure(&run(&dir, &["render", "latin.toml"]), 2, "latin");
    assert!(err.contains("latin.toml:5:13:"), "{err}");
    assert!(err.contains("UTF-8"), "{err}");
    // Cut inside a character at the very end.
    let mut cut = HEAD.as_bytes().to_vec();
    cut.extend_from_slice("# é".as_bytes());
    cut.pop();
    fs::write(dir.join("cut.toml"), &cut).unwrap();
    let err = failure(&run(&dir, &["render", "cut.toml"]), 2, "cut");
    assert!(err.contains("cut.toml:3:3:"), "{err}");
    fs::remove_dir_all(dir).unwrap();
}

/// Renders a scene whose text is `text`; the single line of its error.
fn error_of(name: &str, text: &str) -> String {
    let dir = scratch(name);
    fs::write(dir.join(format!("{name}.toml")), text).unwrap();
    let o = run(&dir, &["render", &format!("{name}.toml")]);
    let err = failure(&o, 2, name);
    assert!(err.starts_with(&format!("vesaray: {name}.toml:")), "{err}");
    assert!(
        !err.chars().any(|c| c.is_control() && c != '\n'),
        "{name}: a control character in {err:?}"
    );
    assert!(err.len() < 400, "{name}: {} bytes: {err}", err.len());
    fs::remove_dir_all(dir).unwrap();
    err
}

fn object(kind: &str) -> String {
    format!(
        "{HEAD}[[object]]\nkind = \"{kind}\"\ncenter = [0, 1, 2]\nradius = 1\ncolor = [1, 1, 1]\n"
    )
}

#[test]
fn quoted_values_are_escaped_and_cut() {
    let err = error_of("escape", &object(r"sph\nere\u001b[31m"));
    assert!(err.contains("escape.toml:4:8:"), "{err}");
    assert!(err.contains(r"`sph\nere\u{1b}[31m`"), "{err}");

    let long = "x".repeat(100_000);
    let err = error_of("long", &object(&long));
    assert!(err.contains("long.toml:4:8:"), "{err}");
    assert!(err.contains(&format!("`{}…`", "x".repeat(60))), "{err}");

    let text = format!("{HEAD}[render]\nfeatures = [\"diffuse\", \"\\u202e\\u0007{long}\"]\n");
    let err = error_of("feature", &text);
    assert!(err.contains(r"\u{202e}\u{7}"), "{err}");
    assert!(err.contains('…'), "{err}");
}

#[test]
fn toml_and_serde_messages_are_escaped_and_cut() {
    // serde quotes a string where a number belongs.
    let long = "y".repeat(100_000);
    let text = format!("{HEAD}[[light]]\nposition = [1, 2, \"{long}\"]\ncolor = [1, 1, 1]\n");
    let err = error_of("string", &text);
    assert!(err.contains("string.toml:4:"), "{err}");
    assert!(err.contains("invalid type"), "{err}");
    // An unknown key, escapes and all.
    let text = format!("{HEAD}\"zo\\u001bom\\n{long}\" = 1\n");
    let err = error_of("key", &text);
    assert!(err.contains("key.toml:3:1:"), "{err}");
    assert!(err.contains(r"unknown field `zo\u{1b}om\n"), "{err}");
    // A raw escape character in a string: toml refuses it, and the
    // piece of the line shown with the message is escaped.
    let text = format!("{HEAD}[[object]]\nkind = \"sph\x1b[31mere\"\n");
    error_of("raw", &text);
    let text = format!("{HEAD}[[object]]\nkind = 'sph\x1b[31mere'\n");
    error_of("raw-literal", &text);
}

#[test]
fn numeric_options_out_of_range_are_exit_2() {
    let dir = scratch("numbers");
    let cases: &[&[&str]] = &[
        &["bench", "--budget", "1e20"],
        &["bench", "--budget", "1e300"],
        &["bench", "--budget", "inf"],
        &["bench", "--budget", "nan"],
        &["bench", "--budget", "-1"],
        &["bench", "--budget", "86401"],
        &["bench", "--runs", "0"],
        &["bench", "--runs", "1e3"],
        &["bench", "--threads", "0"],
        &["render", "--threads", "70000"],
        &["render", "--vram-kib", "4294967296"],
        &["render", "--vram-kib", "100"],
        &["render", "--granularity", "8"],
        &["render", "--spread", "256"],
        &["render", "--search", "-1"],
        &["render", "--palette-size", "0"],
        &["render", "--visibility", "1e2"],
        &["play", "--hold", "1e20"],
        &["play", "--hold", "nan"],
        &["play", "--speed", "1e300x"],
        &["replay", "x.rec", "--hold", "-1"],
        &["palette", "--spreads", "0,256"],
        &["palette", "--sizes", "0"],
        &["palette", "--visibilities", "1,-1"],
        &["testcard", "--mode", "0x108"],
        &["testcard", "--mode", "0x100", "--vram-kib", "inf"],
        &["modes", "--vram-kib", "-64"],
        &["inspect", "1e300", "1"],
    ];
    for args in cases {
        let o = run(&dir, args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(
            err.starts_with("error: ") || err.starts_with("vesaray: "),
            "{args:?}: {err}"
        );
    }
    let o = run(&dir, &["bench", "--budget", "1e20"]);
    assert!(stderr(&o).contains("--budget"), "{}", stderr(&o));
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "files written");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_mode_the_card_cannot_hold_names_the_scene_and_the_option() {
    let dir = scratch("vram");
    let text = format!("{HEAD}[render]\nmode = 0x107\n");
    fs::write(dir.join("big-mode.toml"), text).unwrap();
    for command in ["render", "inspect", "play"] {
        let mut args = vec![command, "big-mode.toml", "--vram-kib", "1024"];
        if command == "inspect" {
            args.extend(["1", "1"]);
        }
        let err = failure(&run(&dir, &args), 2, command);
        for needle in ["big-mode.toml", "0x107", "--vram-kib 1024", "1280 KiB"] {
            assert!(err.contains(needle), "{command}: `{needle}` not in {err}");
        }
    }
    // The mode from the command line: the option is named.
    let err = failure(
        &run(&dir, &["render", "--mode", "0x107", "--vram-kib", "1024"]),
        2,
        "--mode",
    );
    for needle in ["(--mode 0x107)", "--vram-kib 1024", "Figure 1"] {
        assert!(err.contains(needle), "`{needle}` not in {err}");
    }
    let names: Vec<_> = fs::read_dir(&dir).unwrap().collect();
    assert_eq!(names.len(), 1, "files written: {names:?}");
    fs::remove_dir_all(dir).unwrap();
}
