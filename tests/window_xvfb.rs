//! `vesaray play` in a real window, under Xvfb: a screenshot taken during
//! the first hold (after the final activation and the beep) must show
//! exactly Figure 1's video memory through its DAC; on a larger screen the
//! window doubles it (the default scale) and says so in its title, its
//! `WM_CLASS` is `vesaray`, and after `VESA_Close` it shows the DOS text
//! screen with RAY's `Colors used` line and the `C:\>` prompt.
//!
//! Skipped, loudly, when Xvfb or xwd is not installed, unless
//! `VESARAY_REQUIRE_XVFB` is set (as `.ci/run` does), which makes their
//! absence a failure.
#![cfg(feature = "window")]

mod xvfb;
mod xwd;

use xvfb::*;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// `vesaray play --speed instant --hold HOLD` (Figure 1) on `display`,
/// in `dir`, its stdout and stderr piped.
fn play_instant(display: &str, dir: &std::path::Path, hold: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(["play", "--speed", "instant", "--hold", hold])
        .env("DISPLAY", display)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run vesaray play")
}

#[test]
fn play_shows_figure1_exactly_during_the_hold() {
    let Some((xvfb, xwd_tool)) = tools() else {
        return;
    };
    let (_server, display) = start_xvfb(&xvfb, "1024x768x24");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-xvfb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut child = play_instant(&display, &dir, "2");
    let stderr = child.stderr.take().unwrap();
    let mut lines = BufReader::new(stderr).lines();
    let mut log = String::new();
    // Wait for the first hold: the traced picture after the final
    // activation and the beep.
    loop {
        let line = lines
            .next()
            .unwrap_or_else(|| panic!("vesaray ended before the hold; stderr:\n{log}"))
            .unwrap();
        log.push_str(&line);
        log.push('\n');
        if line.contains("holding") {
            assert!(
                line.contains("(done)"),
                "first hold is not the picture: {line}"
            );
            break;
        }
    }
    std::thread::sleep(Duration::from_millis(500));
    let shot = Command::new(&xwd_tool)
        .args(["-root", "-silent", "-display", &display])
        .output()
        .expect("run xwd");
    assert!(shot.status.success(), "xwd failed");
    // The rest of stderr, then the exit status and stdout.
    for line in lines {
        log.push_str(&line.unwrap());
        log.push('\n');
    }
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "exit status {:?}; stderr:\n{log}",
        out.status
    );
    assert!(stdout.contains("Colors used : 255"), "stdout: {stdout}");

    let dump = xwd::parse(&shot.stdout).expect("parse the xwd screenshot");
    let expected = expected_screen();
    match dump.find(&expected, 640, 480) {
        Some((x, y)) => eprintln!("the window shows Figure 1 exactly, at ({x}, {y})"),
        None => {
            let (cx, cy) = ((dump.width - 640) / 2, (dump.height - 480) / 2);
            panic!(
                "the screenshot does not contain ray1.vram through ray1.dac; \
                 {} of 640x480 pixels differ at the centre of the screen",
                dump.differences(&expected, 640, 480, cx, cy)
            );
        }
    }
    // On the same server (a second one started after it may not open).
    play_to_a_closed_or_full_stdout(&display, &dir);
    play_record_stopped_by_a_signal_leaves_no_file(&display);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `play`'s `Colors used` line to a closed pipe (exit 0, quietly) and to
/// a full device (exit 1, one message), never a panic.
fn play_to_a_closed_or_full_stdout(display: &str, dir: &Path) {
    let play = |stdout: Stdio| {
        Command::new(env!("CARGO_BIN_EXE_vesaray"))
            .args([
                "play", "--speed", "instant", "--hold", "0", "--mode", "0x100",
            ])
            .env("DISPLAY", display)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(Stdio::piped())
            .output()
            .expect("run vesaray play")
    };
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = play(Stdio::from(writer));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "play | head: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("vesaray: writing"),
        "{err}"
    );
    let full = std::fs::File::options()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = play(Stdio::from(full));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "play > /dev/full: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.ends_with("vesaray: writing to standard output: No space left on device\n"),
        "{err}"
    );
}

/// `play --record` stopped by a signal in the middle of the run leaves
/// neither the recording nor its temporary file, and exits with status
/// 128 + the signal (SIGINT is a key instead: see window_keys.rs).
fn play_record_stopped_by_a_signal_leaves_no_file(display: &str) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-xvfb-rec-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (signal, number) in [("TERM", 15), ("HUP", 1)] {
        // At the 486DX-33's pace Figure 1 takes minutes.
        let mut child = Command::new(env!("CARGO_BIN_EXE_vesaray"))
            .args(["play", "--speed", "486dx33", "--record", "run.rec"])
            .env("DISPLAY", display)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("run vesaray play");
        // The recording's scratch file is open in `dir`: anonymous
        // (`O_TMPFILE`, seen only among the child's open files) or named.
        let began = Instant::now();
        let real_dir = std::fs::canonicalize(&dir).unwrap();
        let fds = format!("/proc/{}/fd", child.id());
        let open_in_dir = || {
            std::fs::read_dir(&fds)
                .into_iter()
                .flatten()
                .flatten()
                .any(|e| std::fs::read_link(e.path()).is_ok_and(|t| t.starts_with(&real_dir)))
        };
        while !open_in_dir() {
            assert!(
                began.elapsed() < Duration::from_secs(20),
                "no scratch file was opened"
            );
            if let Ok(Some(status)) = child.try_wait() {
                panic!("vesaray play ended early: {status}");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        // Into the run, with the window open.
        std::thread::sleep(Duration::from_millis(1500));
        assert!(child.try_wait().unwrap().is_none(), "play ended early");
        let sent = Command::new("kill")
            .args(["-s", signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(128 + number),
            "SIG{signal}: {:?}, stderr:\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(left.is_empty(), "SIG{signal} left {left:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn play_doubles_the_screen_names_its_window_and_ends_at_the_dos_prompt() {
    let Some((xvfb, xwd_tool)) = tools() else {
        return;
    };
    for tool in ["xwininfo", "xprop"] {
        assert!(
            which(tool).is_some(),
            "{tool} is needed (apt-get install -y x11-utils; .ci/run does)"
        );
    }
    // 1280x960 (640x480 doubled) fits this screen: the default scale is 2.
    let (_server, display) = start_xvfb(&xvfb, "1600x1200x24");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-xvfb-dos-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut child = play_instant(&display, &dir, "3");
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut log = String::new();
    let mut wait_for = |what: &str| loop {
        let line = lines
            .next()
            .unwrap_or_else(|| panic!("vesaray ended before `{what}`; stderr:\n{log}"))
            .unwrap();
        log.push_str(&line);
        log.push('\n');
        if line.contains("holding") {
            assert!(line.contains(what), "expected a hold at `{what}`: {line}");
            break;
        }
    };
    wait_for("(done)");
    std::thread::sleep(Duration::from_millis(700));
    let dump = screenshot(&xwd_tool, &display);
    let figure = doubled(&expected_screen(), 640, 2);
    let at = dump.find(&figure, 1280, 960);
    let (name, class) = window_properties(&display).expect("the window and its properties");
    assert!(
        at.is_some(),
        "the screen does not show Figure 1 doubled (1280x960)"
    );
    assert!(name.contains("mode 0x101 640x480 scale 2 |"), "{name}");
    assert!(name.contains("| done"), "{name}");
    assert_eq!(class, "WM_CLASS(STRING) = \"vesaray\", \"vesaray\"");

    wait_for("(palette)");
    wait_for("(text mode)");
    std::thread::sleep(Duration::from_millis(300));
    // The 720x400 text screen at 4:3 (720x540), doubled like the mode
    // (the window has room for it), and the title says so. The cursor
    // blinks: a screenshot shows it on or off.
    let (on, off) = (
        doubled(&stretched(&expected_dos_screen(true), 720, 540), 720, 2),
        doubled(&stretched(&expected_dos_screen(false), 720, 540), 720, 2),
    );
    let dump = screenshot(&xwd_tool, &display);
    let (name, _) = window_properties(&display).expect("the window and its properties");
    let found = dump
        .find(&on, 1440, 1080)
        .or_else(|| dump.find(&off, 1440, 1080));
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "exit status {:?}", out.status);
    assert!(String::from_utf8_lossy(&out.stdout).contains("Colors used : 255"));
    assert!(
        name.contains("| text mode 80x25 scale 2 4:3 (400 lines as 1080) |"),
        "{name}"
    );
    match found {
        Some((x, y)) => eprintln!("the window shows the DOS screen at 4:3, at ({x}, {y})"),
        None => {
            let (cx, cy) = (
                dump.width.saturating_sub(1440) / 2,
                dump.height.saturating_sub(1080) / 2,
            );
            panic!(
                "the screenshot does not show the DOS screen; {} of 1440x1080 pixels differ at the centre",
                dump.differences(&on, 1440, 1080, cx, cy)
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
