//! `-` as standard input and standard output, in every command that
//! reads or writes files: the bytes on standard output are the file's
//! bytes, every message goes to standard error then, at most one output
//! is standard output, and binary data is never written to a terminal.

#[allow(dead_code)]
mod common;

use std::fs;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use vesaray::ray::raytrace::Ending;

use common::{bin, fixture, scratch, stderr};

/// Runs `args` in `dir` with `input` on standard input (nothing: closed).
fn run_with_input(dir: &Path, args: &[&str], input: &[u8]) -> Output {
    let mut child = bin()
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

fn ok(out: &Output) {
    assert!(out.status.success(), "{}", stderr(out));
}

/// Runs `args` with `input` and checks that standard output holds the
/// bytes of `file` and `Colors used` went to standard error; returns them.
fn stdout_is_file(dir: &Path, args: &[&str], input: &[u8], file: &Path) -> Vec<u8> {
    let out = run_with_input(dir, args, input);
    ok(&out);
    assert_eq!(out.stdout, fs::read(file).unwrap(), "{args:?}");
    assert!(
        stderr(&out).contains("Colors used : 255"),
        "{}",
        stderr(&out)
    );
    out.stdout
}

/// `render --OPTION -` writes on standard output the bytes `render
/// --OPTION FILE` writes into FILE, and `Colors used` goes to standard
/// error.
fn same_as_file(dir: &Path, option: &str, extra: &[&str]) -> Vec<u8> {
    let file = dir.join(format!("out{option}"));
    let mut args = vec!["render", option, file.to_str().unwrap()];
    args.extend_from_slice(extra);
    ok(&run_with_input(dir, &args, b""));
    let mut args = vec!["render", option, "-"];
    args.extend_from_slice(extra);
    stdout_is_file(dir, &args, b"", &file)
}

#[test]
fn render_pipes_its_tga_into_cmp() {
    // The shell pipeline of the issue, as a user types it.
    let script = format!(
        "set -o pipefail; '{}' render --tga - | cmp - '{}'",
        env!("CARGO_BIN_EXE_vesaray"),
        fixture("ray1/ray1.tga").display()
    );
    let out = Command::new("bash").args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout.is_empty(), "cmp found a difference");
}

#[test]
fn every_render_output_can_be_standard_output() {
    let dir = scratch("render");
    let tga = same_as_file(&dir, "--tga", &[]);
    assert_eq!(tga, fs::read(fixture("ray1/ray1.tga")).unwrap());
    let vram = same_as_file(&dir, "--vram", &[]);
    assert_eq!(vram, fs::read(fixture("ray1/ray1.vram")).unwrap());
    let dac = same_as_file(&dir, "--dac", &[]);
    assert_eq!(dac, fs::read(fixture("ray1/ray1.dac")).unwrap());
    let png = same_as_file(&dir, "--png", &[]);
    assert!(png.starts_with(b"\x89PNG"));
    same_as_file(&dir, "--screen-png", &[]);
    let gif = same_as_file(&dir, "--gif", &["--speed", "instant"]);
    assert!(gif.starts_with(b"GIF89a"));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn json_goes_to_standard_error_beside_data_on_standard_output() {
    let dir = scratch("json");
    let out = run_with_input(&dir, &["render", "--tga", "-", "--json"], b"");
    ok(&out);
    assert_eq!(out.stdout, fs::read(fixture("ray1/ray1.tga")).unwrap());
    let err = stderr(&out);
    let start = err.find('{').expect("the JSON on standard error");
    let json: serde_json::Value = serde_json::from_str(err[start..].trim()).unwrap();
    assert_eq!(json["colors_used"], 255);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn render_reads_the_scene_from_standard_input() {
    let dir = scratch("stdin");
    let scene = fs::read(fixture("ray1/ray1.toml")).unwrap();
    let out = run_with_input(&dir, &["render", "-", "--tga", "-"], &scene);
    ok(&out);
    assert_eq!(out.stdout, fs::read(fixture("ray1/ray1.tga")).unwrap());
    // A bad scene on standard input: its line and column, exit 2.
    let out = run_with_input(&dir, &["render", "-"], b"camera = [0, 0]\n");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains(":1:"), "{}", stderr(&out));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn at_most_one_output_is_standard_output() {
    let dir = scratch("two");
    let out = run_with_input(&dir, &["render", "--tga", "-", "--png", "-"], b"");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(
        stderr(&out).contains("--tga and --png both name standard output"),
        "{}",
        stderr(&out)
    );
    assert!(common::names(&dir).is_empty(), "{:?}", common::names(&dir));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn standard_output_that_is_an_input_is_refused() {
    // `render scene.toml --tga - >> scene.toml` would write into the scene.
    let dir = scratch("alias");
    let scene = dir.join("scene.toml");
    fs::copy(fixture("ray1/ray1.toml"), &scene).unwrap();
    let before = fs::read(&scene).unwrap();
    let append = fs::OpenOptions::new().append(true).open(&scene).unwrap();
    let out = bin()
        .current_dir(&dir)
        .args(["render", "scene.toml", "--tga", "-"])
        .stdin(Stdio::null())
        .stdout(append)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("the scene file"), "{}", stderr(&out));
    assert_eq!(fs::read(&scene).unwrap(), before);
    let _ = fs::remove_dir_all(&dir);
}

/// A pseudo-terminal's two ends: the controller and the terminal.
fn pty() -> (fs::File, fs::File) {
    use std::os::fd::FromRawFd;
    // SAFETY: plain libc calls on descriptors this function owns.
    unsafe {
        let controller = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY);
        assert!(controller >= 0);
        assert_eq!(libc::grantpt(controller), 0);
        assert_eq!(libc::unlockpt(controller), 0);
        let name = libc::ptsname(controller);
        assert!(!name.is_null());
        let terminal = libc::open(name, libc::O_RDWR | libc::O_NOCTTY);
        assert!(terminal >= 0);
        (
            fs::File::from_raw_fd(controller),
            fs::File::from_raw_fd(terminal),
        )
    }
}

#[test]
fn binary_data_is_not_written_to_a_terminal() {
    let dir = scratch("tty");
    let (_controller, terminal) = pty();
    let script = fixture("ray1/ray1.toml");
    for args in [
        vec!["render", "--tga", "-"],
        vec!["testcard", "--mode", "0x101", "--dac", "-"],
        vec!["render", script.to_str().unwrap(), "--png", "-"],
    ] {
        let out = bin()
            .current_dir(&dir)
            .args(&args)
            .stdin(Stdio::null())
            .stdout(terminal.try_clone().unwrap())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("standard output is a terminal"),
            "{}",
            stderr(&out)
        );
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn testcard_and_bios_script_write_to_standard_output() {
    let dir = scratch("testcard");
    let file = dir.join("card.vram");
    let f = file.to_str().unwrap();
    ok(&run_with_input(
        &dir,
        &["testcard", "--mode", "101h", "--vram", f],
        b"",
    ));
    let out = run_with_input(&dir, &["testcard", "--mode", "101h", "--vram", "-"], b"");
    ok(&out);
    assert_eq!(out.stdout, fs::read(&file).unwrap());
    assert!(stderr(&out).contains("Test card in mode 0x101"));
    // A script from standard input, its result on standard output.
    let script = fs::read(fixture("bios/vbe-modes.bin")).unwrap();
    let result = dir.join("vbe-modes.out");
    let r = result.to_str().unwrap();
    ok(&run_with_input(
        &dir,
        &["bios-script", "-", "--out", r],
        &script,
    ));
    let out = run_with_input(&dir, &["bios-script", "-", "--out", "-"], &script);
    ok(&out);
    assert_eq!(out.stdout, fs::read(&result).unwrap());
    assert!(!out.stdout.is_empty());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn replay_reads_and_writes_streams() {
    let dir = scratch("replay");
    let rec = dir.join("fig1.rec");
    common::record_figure1(&rec, Ending::File);
    let recording = fs::read(&rec).unwrap();
    let r = rec.to_str().unwrap();
    for (option, extra) in [("--screen-png", vec!["--at", "picture"]), ("--gif", vec![])] {
        let file = dir.join(format!("out{option}"));
        let mut args = vec!["replay", r, option, file.to_str().unwrap()];
        args.extend_from_slice(&extra);
        ok(&run_with_input(&dir, &args, b""));
        // The recording from standard input, the output to standard output.
        let mut args = vec!["replay", "-", option, "-"];
        args.extend_from_slice(&extra);
        stdout_is_file(&dir, &args, &recording, &file);
    }
    // The call log of a recording on standard input.
    let out = run_with_input(&dir, &["replay", "-", "--log"], &recording);
    ok(&out);
    let log = run_with_input(&dir, &["replay", r, "--log"], b"");
    assert_eq!(out.stdout, log.stdout);
    assert!(!out.stdout.is_empty());
    let _ = fs::remove_dir_all(&dir);
}
