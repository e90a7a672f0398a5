//! The command line's words and commands: one meaning per option name
//! (`--plain`, `--precision f32`, the old spellings as hidden aliases),
//! contradictions refused, clap-style option errors, the messages without
//! a display, `estimate`, `render --json`, completions and the man page.

#[allow(dead_code)]
mod common;

use std::fs;

use common::{bin, fixture, run, scratch, stderr};
use vesaray::live::cost::{picture_work, CostModel};
use vesaray::paths::engine::Engine;
use vesaray::ray::raytrace::Ending;
use vesaray::ray::RaySvga;
use vesaray::ray::{Call, CallLog};
use vesaray::scene::Scene;
use vesaray::vesa::CardConfig;

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn plain_and_f32_with_their_old_spellings_give_the_reference_bytes() {
    let dir = scratch("plain");
    for (name, args) in [
        ("plain.tga", &["--plain"][..]),
        ("faithful.tga", &["--faithful"]),
        ("f32.tga", &["--precision", "f32"]),
        ("old-f32.tga", &["--precision", "faithful"]),
    ] {
        let mut all = vec!["render", "--tga", name];
        all.extend_from_slice(args);
        let o = run(&dir, &all);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert_eq!(
            fs::read(dir.join(name)).unwrap(),
            fs::read(fixture("ray1/ray1.tga")).unwrap(),
            "{args:?}"
        );
    }
    // The new names are the ones the help shows; the old ones are hidden.
    let help = stdout(&run(&dir, &["render", "--help"]));
    assert!(help.contains("--plain") && help.contains("f32"), "{help}");
    assert!(!help.contains("--faithful"), "{help}");
    assert!(!help.contains("faithful"), "{help}");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn contradictory_engine_options_are_refused_naming_both() {
    let dir = scratch("contradictions");
    for (args, names) in [
        (&["--plain", "--threads", "4"][..], ["--plain", "--threads"]),
        (&["--faithful", "--threads", "4"], ["--plain", "--threads"]),
        (&["--threads", "2", "--plain"], ["--plain", "--threads"]),
        (
            &["--plain", "--precision", "robust"],
            ["--plain", "--precision robust"],
        ),
    ] {
        let mut all = vec!["render", "--tga", "x.tga"];
        all.extend_from_slice(args);
        let o = run(&dir, &all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        for name in names {
            assert!(err.contains(name), "{args:?}: {err}");
        }
        assert!(o.stdout.is_empty());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "{args:?}");
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bench_calls_the_plain_port_plain_and_still_takes_faithful() {
    let dir = scratch("bench-names");
    let scene = fixture("scenes/fig1-0x100.toml");
    let scene = scene.to_str().unwrap();
    for name in ["plain", "faithful"] {
        let o = run(
            &dir,
            &[
                "bench", scene, "--paths", name, "--runs", "1", "--budget", "0", "--json",
            ],
        );
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let paths: Vec<&str> = doc
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["path"].as_str().unwrap())
            .collect();
        assert_eq!(paths, ["plain"], "{name}");
    }
    let o = run(&dir, &["bench", "--help"]);
    assert!(
        stdout(&o).contains("plain,fast,robust,f64"),
        "{}",
        stdout(&o)
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn card_and_feature_options_fail_in_clap_style() {
    let dir = scratch("clap-style");
    for (args, needle) in [
        (&["--vram-kib", "100"][..], "multiple of 64 KiB"),
        (&["--vram-kib", "lots"], "not a whole number of KiB"),
        (&["--granularity", "8"], "4, 16, 32 or 64"),
        (&["--features", "diffuse,glossy"], "glossy"),
    ] {
        let mut all = vec!["render"];
        all.extend_from_slice(args);
        let o = run(&dir, &all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(
            err.starts_with(&format!(
                "error: invalid value '{}' for '{}",
                args[1], args[0]
            )),
            "{args:?}: {err}"
        );
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("vesaray:"), "{args:?}: {err}");
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn without_a_display_the_message_names_the_command_once() {
    let dir = scratch("no-display");
    let o = run(&dir, &["play"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.starts_with("vesaray: play needs a display"), "{err}");
    assert!(!err.contains("vesaray: vesaray"), "{err}");
    if cfg!(feature = "window") {
        assert!(err.contains("DISPLAY is not set"), "{err}");
    }
    assert!(err.contains("vesaray render"), "{err}");
    fs::remove_dir_all(dir).unwrap();
}

#[cfg(feature = "window")]
#[test]
fn a_display_that_refuses_is_named() {
    let dir = scratch("refused");
    // A display number no X server listens on.
    let o = bin()
        .current_dir(&dir)
        .env("DISPLAY", ":7391")
        .args(["play"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("the display `:7391` (DISPLAY) refused"),
        "{err}"
    );
    assert!(!err.contains("DISPLAY is not set"), "{err}");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn one_window_move_is_singular() {
    let dir = scratch("singular");
    let o = run(&dir, &["testcard", "--mode", "0x102"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        "Test card in mode 0x102 (800x600, 16 colours): 1 window move\n"
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn inspect_help_lists_the_arguments_as_its_usage_does() {
    for flag in ["-h", "--help"] {
        let o = bin().args(["inspect", flag]).output().unwrap();
        assert!(o.status.success());
        let help = stdout(&o);
        assert!(help.contains("[SCENE] <X> <Y>"), "{help}");
        assert!(
            help.contains("\n  <X> ") && help.contains("\n  <Y> "),
            "{help}"
        );
        assert!(!help.contains("[X Y]"), "{help}");
    }
}

/// The seconds per CPU model of Figure 1, as `play`'s title computes them.
fn figure1_seconds() -> Vec<(String, f64)> {
    let work = picture_work(&Scene::figure1());
    [CostModel::I486DX_33, CostModel::I486SX_25]
        .iter()
        .map(|m| (m.name.to_string(), m.seconds(&work)))
        .collect()
}

/// Whether `a` and `b` name the same models with the same seconds (to
/// the last digits JSON's decimal text keeps).
fn same_estimates(a: &[(String, f64)], b: &[(String, f64)]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|((m, x), (n, y))| m == n && (x - y).abs() <= 1e-9 * y.abs())
}

fn estimates(doc: &serde_json::Value) -> Vec<(String, f64)> {
    doc.as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["cpu"].as_str().unwrap().to_string(),
                e["seconds"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn estimate_prints_the_486_times_without_a_display() {
    let dir = scratch("estimate");
    let o = run(&dir, &["estimate", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (got, want) = (estimates(&doc["estimates"]), figure1_seconds());
    assert!(same_estimates(&got, &want), "{got:?} {want:?}");
    assert_eq!(doc["mode"], "0x101");
    assert_eq!(doc["work"]["pixels"], 640 * 480);
    let o = run(&dir, &["estimate"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    // Figure 1 on a 486DX-33: 84 s, inside the article's one to three
    // minutes.
    assert!(text.contains("486DX-33       1:24"), "{text}");
    assert!(text.contains("486SX-25"), "{text}");
    // The overrides of `render` apply: a smaller mode is less work.
    let o = run(&dir, &["estimate", "--json", "--mode", "0x100"]);
    let small: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(small["work"]["pixels"], 640 * 400);
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn render_json_summarises_the_run() {
    let dir = scratch("render-json");
    let o = run(
        &dir,
        &["render", "--json", "--tga", "a.tga", "--dac", "a.dac"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("wrote no file"), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["colors_used"], 255);
    // The activations of the run, as the card saw them.
    let mut log = CallLog::new(RaySvga::new(CardConfig::default()));
    Engine::PLAIN
        .trace(&Scene::figure1(), &mut log, &mut (), false, Ending::File)
        .unwrap();
    let activations = log.calls().iter().filter(|c| **c == Call::Activate).count();
    assert_eq!(doc["activations"], activations as u64);
    assert_eq!(
        doc["files"],
        serde_json::json!([
            {"option": "--tga", "path": "a.tga"},
            {"option": "--dac", "path": "a.dac"},
        ])
    );
    assert!(doc["wall_seconds"].as_f64().unwrap() > 0.0);
    let (got, want) = (estimates(&doc["estimate"]), figure1_seconds());
    assert!(same_estimates(&got, &want), "{got:?} {want:?}");
    assert_eq!(
        fs::read(dir.join("a.tga")).unwrap(),
        fs::read(fixture("ray1/ray1.tga")).unwrap()
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn render_without_an_output_says_it_wrote_no_file() {
    let dir = scratch("no-output");
    let o = run(&dir, &["render"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "Colors used : 255\n");
    let err = stderr(&o);
    assert!(
        err.contains("wrote no file") && err.contains("--tga FILE"),
        "{err}"
    );
    let o = run(&dir, &["render", "--tga", "a.tga"]);
    assert!(!stderr(&o).contains("wrote no file"), "{}", stderr(&o));
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn completions_and_man_page() {
    for shell in ["bash", "zsh", "fish"] {
        let o = bin().args(["completions", shell]).output().unwrap();
        assert!(o.status.success(), "{shell}: {}", stderr(&o));
        let script = stdout(&o);
        for word in ["vesaray", "estimate", "--screen-png", "--plain"] {
            assert!(script.contains(word), "{shell}: {word} missing");
        }
    }
    let o = bin().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin().args(["man"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let page = stdout(&o);
    assert!(
        page.starts_with(".ie") || page.contains(".TH vesaray"),
        "{page}"
    );
    assert!(
        page.contains("render") && page.contains("estimate"),
        "{page}"
    );
    let o = bin().args(["man", "render"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let page = stdout(&o);
    assert!(
        page.contains(".TH render") || page.contains("render"),
        "{page}"
    );
    assert!(page.contains("\\-\\-plain"), "{page}");
    let o = bin().args(["man", "nosuch"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nosuch"), "{}", stderr(&o));
}

/// `play --help` ends with the key table, and the README has the same
/// table, row for row.
#[test]
fn play_help_and_the_readme_have_one_key_table() {
    let help = std::process::Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(["play", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    assert!(
        help.contains(&vesaray::live::play::key_table_text()),
        "{help}"
    );
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    for (keys, what) in vesaray::live::play::KEY_TABLE {
        let row = format!("| {keys} | {what} |");
        assert!(readme.contains(&row), "README lacks the row {row}");
    }
}
