//! File names that are not UTF-8 or hold control characters, given to
//! every file option of every command, and bytes that are not UTF-8 given
//! to every other option: no run panics, no message carries a raw control
//! character, and a message that names such a file shows its bad bytes
//! escaped (`\xff`, `\u{1b}`), as TOML errors quote file text.

#[allow(dead_code)]
mod common;

use std::ffi::{OsStr, OsString};
use std::os::unix::ffi::{OsStrExt, OsStringExt};
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

use vesaray::ray::raytrace::Ending;

/// A name with a byte that is not UTF-8 and an escape sequence in it.
fn odd(stem: &str, ext: &str) -> OsString {
    let mut b = b"\xff\x1b[31m".to_vec();
    b.extend_from_slice(stem.as_bytes());
    b.push(b'.');
    b.extend_from_slice(ext.as_bytes());
    OsString::from_vec(b)
}

/// How `odd(stem, ext)` is shown in a message.
fn shown(stem: &str, ext: &str) -> String {
    format!(r"\xff\u{{1b}}[31m{stem}.{ext}")
}

fn run(dir: &Path, args: &[OsString]) -> Output {
    common::bin()
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// Checks that a run did not panic and printed no raw control character.
fn sane(args: &[OsString], out: &Output) {
    let err = common::stderr(out);
    let what = format!("{args:?}: {err}");
    assert_ne!(out.status.code(), Some(101), "{what}");
    assert!(!err.contains("panicked"), "{what}");
    assert!(
        !out.stderr
            .iter()
            .any(|&b| b == 0x1b || b == 0x07 || b == b'\r'),
        "{what}"
    );
}

fn os(words: &[&str]) -> Vec<OsString> {
    words.iter().map(OsString::from).collect()
}

/// The inputs under odd names in `dir`: a scene, a BIOS script and a
/// recording.
fn inputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let scene = dir.join(odd("scene", "toml"));
    std::fs::copy(common::fixture("scenes/fig1-0x100.toml"), &scene).unwrap();
    let script = dir.join(odd("script", "bin"));
    std::fs::copy(common::fixture("bios/dac.bin"), &script).unwrap();
    let rec = dir.join(odd("run", "rec"));
    common::record_figure1(&rec, Ending::File);
    (scene, script, rec)
}

#[test]
fn odd_names_as_every_file_option_of_every_command() {
    let dir = common::scratch("files");
    let (scene, script, rec) = inputs(&dir);
    let o = |stem: &str, ext: &str| dir.join(odd(stem, ext)).into_os_string();
    let (s, b, r) = (
        scene.into_os_string(),
        script.into_os_string(),
        rec.into_os_string(),
    );
    let cases: Vec<(Vec<OsString>, Vec<OsString>)> = vec![
        (
            [
                os(&["render"]),
                vec![s.clone()],
                os(&["--json", "--tga"]),
                vec![o("a", "tga")],
            ]
            .concat(),
            vec![o("a", "tga")],
        ),
        (
            [
                os(&["render"]),
                vec![s.clone()],
                os(&["--png"]),
                vec![o("b", "png")],
                os(&["--screen-png"]),
                vec![o("c", "png")],
                os(&["--vram"]),
                vec![o("d", "vram")],
                os(&["--dac"]),
                vec![o("e", "dac")],
                os(&["--gif"]),
                vec![o("f", "gif")],
                os(&["--speed", "instant"]),
            ]
            .concat(),
            vec![
                o("b", "png"),
                o("c", "png"),
                o("d", "vram"),
                o("e", "dac"),
                o("f", "gif"),
            ],
        ),
        (
            [
                os(&["bios-script"]),
                vec![b.clone()],
                os(&["--out"]),
                vec![o("g", "out")],
            ]
            .concat(),
            vec![o("g", "out")],
        ),
        (
            [os(&["bios-script", "--text"]), vec![b.clone()]].concat(),
            vec![],
        ),
        (
            [
                os(&["replay"]),
                vec![r.clone()],
                os(&["--screen-png"]),
                vec![o("h", "png")],
            ]
            .concat(),
            vec![o("h", "png")],
        ),
        (
            [
                os(&["replay"]),
                vec![r.clone()],
                os(&["--gif"]),
                vec![o("i", "gif")],
            ]
            .concat(),
            vec![o("i", "gif")],
        ),
        ([os(&["replay", "--log"]), vec![r.clone()]].concat(), vec![]),
        (
            [
                os(&["inspect", "--json"]),
                vec![s.clone()],
                os(&["320", "200"]),
            ]
            .concat(),
            vec![],
        ),
        (
            [os(&["estimate", "--json"]), vec![s.clone()]].concat(),
            vec![],
        ),
        (
            [
                os(&["testcard", "--mode", "0x100", "--screen-png"]),
                vec![o("j", "png")],
                os(&["--vram"]),
                vec![o("k", "vram")],
                os(&["--dac"]),
                vec![o("l", "dac")],
            ]
            .concat(),
            vec![o("j", "png"), o("k", "vram"), o("l", "dac")],
        ),
        (
            [
                os(&["bench", "--json", "--paths", "fast", "--runs", "1"]),
                vec![s.clone()],
                os(&["--plot"]),
                vec![o("m", "png")],
            ]
            .concat(),
            vec![o("m", "png")],
        ),
    ];
    for (args, made) in cases {
        let out = run(&dir, &args);
        sane(&args, &out);
        assert!(out.status.success(), "{args:?}: {}", common::stderr(&out));
        for m in made {
            assert!(Path::new(&m).is_file(), "{args:?}: {m:?} not written");
        }
    }
    // A scene a play cannot show (no display): an error, no panic.
    let args = [
        os(&["play"]),
        vec![s],
        os(&["--record"]),
        vec![o("n", "rec")],
    ]
    .concat();
    sane(&args, &run(&dir, &args));
}

#[test]
fn a_missing_or_unwritable_odd_name_is_named_escaped() {
    let dir = common::scratch("missing");
    let missing = |stem: &str, ext: &str| dir.join(odd(stem, ext)).into_os_string();
    let nowhere = |stem: &str, ext: &str| {
        dir.join(odd("no-dir", "d"))
            .join(odd(stem, ext))
            .into_os_string()
    };
    let cases: Vec<(Vec<OsString>, String)> = vec![
        (
            [os(&["render"]), vec![missing("s", "toml")]].concat(),
            shown("s", "toml"),
        ),
        (
            [os(&["render", "--tga"]), vec![nowhere("t", "tga")]].concat(),
            shown("t", "tga"),
        ),
        (
            [os(&["bios-script", "--text"]), vec![missing("b", "bin")]].concat(),
            shown("b", "bin"),
        ),
        (
            [os(&["replay", "--log"]), vec![missing("r", "rec")]].concat(),
            shown("r", "rec"),
        ),
        (
            [os(&["estimate"]), vec![missing("e", "toml")]].concat(),
            shown("e", "toml"),
        ),
        (
            [
                os(&["testcard", "--mode", "0x101", "--dac"]),
                vec![nowhere("d", "dac")],
            ]
            .concat(),
            shown("d", "dac"),
        ),
    ];
    for (args, name) in cases {
        let out = run(&dir, &args);
        sane(&args, &out);
        assert!(!out.status.success(), "{args:?}");
        let err = common::stderr(&out);
        assert!(err.contains(&name), "{args:?}: {err} lacks {name}");
    }
}

/// The options of `command` that take a value other than a file name
/// (those are tried by the tests above), as its `--help` lists them.
fn value_options(command: &str) -> Vec<String> {
    let out = run(Path::new("."), &os(&[command, "--help"]));
    let help = String::from_utf8(out.stdout).unwrap();
    help.lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let rest = l.strip_prefix("--")?;
            let (name, after) = rest.split_once(' ')?;
            (after.starts_with('<') && !after.starts_with("<FILE>")).then(|| format!("--{name}"))
        })
        .collect()
}

#[test]
fn bytes_that_are_not_utf8_as_every_other_option_value() {
    let dir = common::scratch("values");
    let bad = OsStr::from_bytes(b"\xff\x1b]0;x\x07").to_os_string();
    let commands = [
        "render",
        "play",
        "replay",
        "modes",
        "testcard",
        "inspect",
        "palette",
        "bench",
        "bios-script",
        "estimate",
    ];
    let mut tried = 0;
    for command in commands {
        for option in value_options(command) {
            let args = vec![
                OsString::from(command),
                OsString::from(&option),
                bad.clone(),
            ];
            let out = run(&dir, &args);
            sane(&args, &out);
            tried += 1;
        }
        // And as the positional words.
        let args = vec![
            OsString::from(command),
            bad.clone(),
            bad.clone(),
            bad.clone(),
        ];
        sane(&args, &run(&dir, &args));
    }
    assert!(tried > 40, "only {tried} options found");
}
