//! `vesaray play` under Xvfb as an emulator user drives it, keys sent
//! with xdotool and the screen read with xwd: Space goes on at a key
//! wait; 640x400 is shown at 4:3; the text screen is the VGA's (the
//! font's own glyph bits in 9-pixel cells, a blinking cursor); a speed
//! key changes the title's estimate at once; Esc keeps a recording, cut
//! short, that `replay` plays and says so; SIGINT does the same.
//!
//! Skipped, loudly, when Xvfb or xwd is not installed, unless
//! `VESARAY_REQUIRE_XVFB` is set (as `.ci/run` does).
#![cfg(feature = "window")]

mod xvfb;
mod xwd;

use std::io::{BufRead, BufReader, Lines};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use xvfb::*;

/// `vesaray play ARGS` on `display` in `dir`, stderr read line by line
/// on a thread (so that a wait for a line can time out).
fn play(display: &str, dir: &Path, args: &[&str]) -> (Child, Receiver<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .arg("play")
        .args(args)
        .env("DISPLAY", display)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run vesaray play");
    let lines: Lines<BufReader<ChildStderr>> = BufReader::new(child.stderr.take().unwrap()).lines();
    let (send, receive) = channel();
    std::thread::spawn(move || {
        for line in lines.map_while(Result::ok) {
            if send.send(line).is_err() {
                break;
            }
        }
    });
    (child, receive)
}

/// Waits (at most `secs`) for a line of stderr containing `what`; the
/// lines read meanwhile are kept in `log`.
fn wait_line(lines: &Receiver<String>, what: &str, secs: u64, log: &mut String) -> bool {
    let until = Instant::now() + Duration::from_secs(secs);
    while let Some(left) = until.checked_duration_since(Instant::now()) {
        match lines.recv_timeout(left) {
            Ok(line) => {
                log.push_str(&line);
                log.push('\n');
                if line.contains(what) {
                    return true;
                }
            }
            Err(_) => return false,
        }
    }
    false
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vesaray-keys-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Space at each key wait goes on (today it paused); the text screen is
/// then the VGA's, pixel for pixel at 4:3, with a cursor that blinks.
#[test]
fn space_goes_on_and_the_text_screen_is_the_vgas_with_a_blinking_cursor() {
    let Some((xvfb, xwd_tool)) = tools() else {
        return;
    };
    let (_server, display) = start_xvfb(&xvfb, "1024x768x24");
    let dir = scratch("space");
    let (child, lines) = play(&display, &dir, &["--speed", "instant"]);
    let mut log = String::new();
    for phase in ["done:", "palette:"] {
        assert!(
            wait_line(&lines, &format!("{phase} press a key"), 60, &mut log),
            "no `{phase}` wait; stderr:\n{log}"
        );
        std::thread::sleep(Duration::from_millis(300));
        press(&display, "space");
    }
    assert!(
        wait_line(&lines, "text mode: press a key", 20, &mut log),
        "Space did not go on; stderr:\n{log}"
    );
    // 720x540 at 1 in this 1024x768 screen; the cursor blinks 16 frames
    // on and 16 off at 70 Hz (0.46 s a period): of screenshots 0.1 s
    // apart, some show it and some do not, and every one is exact.
    let (on, off) = (
        stretched(&expected_dos_screen(true), 720, 540),
        stretched(&expected_dos_screen(false), 720, 540),
    );
    let (mut seen_on, mut seen_off) = (0, 0);
    for _ in 0..10 {
        let dump = screenshot(&xwd_tool, &display);
        match (dump.find(&on, 720, 540), dump.find(&off, 720, 540)) {
            (Some(_), _) => seen_on += 1,
            (_, Some(_)) => seen_off += 1,
            _ => panic!(
                "the text screen is not the VGA's: {} of 720x540 pixels differ at the centre",
                dump.differences(&on, 720, 540, 152, 114)
            ),
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(seen_on > 0 && seen_off > 0, "on {seen_on}, off {seen_off}");
    let name = title(&display);
    assert!(
        name.contains("text mode 80x25 scale 1 4:3 (400 lines as 540)"),
        "{name}"
    );
    press(&display, "space");
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{:?}; stderr:\n{log}", out.status);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mode 100h (640x400) is shown at 4:3: 640x480, each 5 lines as 6.
#[test]
fn a_640x400_screen_is_shown_at_four_by_three() {
    let Some((xvfb, xwd_tool)) = tools() else {
        return;
    };
    let dir = scratch("aspect");
    // The card's own pixels, from render.
    let png = dir.join("screen.png");
    let rendered = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(["render", "--mode", "0x100", "--screen-png"])
        .arg(&png)
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(rendered.status.success(), "{rendered:?}");
    let card = image::open(&png).unwrap().to_rgb8();
    assert_eq!(card.dimensions(), (640, 400));
    let pixels: Vec<u32> = card
        .pixels()
        .map(|p| (u32::from(p[0]) << 16) | (u32::from(p[1]) << 8) | u32::from(p[2]))
        .collect();
    let shown = stretched(&pixels, 640, 480);
    let (_server, display) = start_xvfb(&xvfb, "1024x768x24");
    let args = ["--speed", "instant", "--hold", "3", "--mode", "0x100"];
    let (mut child, lines) = play(&display, &dir, &args);
    let mut log = String::new();
    assert!(wait_line(&lines, "holding", 60, &mut log), "{log}");
    std::thread::sleep(Duration::from_millis(500));
    let dump = screenshot(&xwd_tool, &display);
    let name = title(&display);
    let found = dump.find(&shown, 640, 480);
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        name.contains("mode 0x100 640x400 scale 1 4:3 (400 lines as 480)"),
        "{name}"
    );
    assert!(
        found.is_some(),
        "640x400 is not shown as 640x480: {} pixels differ at the centre",
        dump.differences(&shown, 640, 480, 192, 144)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// F11 steps the speed down to the 486SX-25: the title's estimate says so
/// at once.
#[test]
fn a_speed_key_changes_the_titles_estimate() {
    let Some((xvfb, _)) = tools() else {
        return;
    };
    let (_server, display) = start_xvfb(&xvfb, "1024x768x24");
    let dir = scratch("speed");
    let (child, _lines) = play(&display, &dir, &["--speed", "486dx33"]);
    let began = Instant::now();
    while !title(&display).contains("486DX-33") {
        assert!(began.elapsed() < Duration::from_secs(20), "no title");
        std::thread::sleep(Duration::from_millis(100));
    }
    press(&display, "F11");
    let began = Instant::now();
    let mut name = title(&display);
    while !name.contains("| 486sx25") && began.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(50));
        name = title(&display);
    }
    press(&display, "Escape");
    let out = child.wait_with_output().unwrap();
    assert!(
        name.contains("486SX-25 ") && name.contains("| 486sx25"),
        "{name}"
    );
    assert!(out.status.success(), "{:?}", out.status);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Esc, and SIGINT, keep the recording: cut short after the last complete
/// row, and `replay` plays it and says so.
#[test]
fn escape_and_sigint_keep_a_replayable_cut_recording() {
    let Some((xvfb, _)) = tools() else {
        return;
    };
    let (_server, display) = start_xvfb(&xvfb, "1024x768x24");
    for how in ["Escape", "SIGINT"] {
        let dir = scratch(how);
        let args = ["--speed", "4x", "--record", "run.rec"];
        let (child, lines) = play(&display, &dir, &args);
        let mut log = String::new();
        std::thread::sleep(Duration::from_millis(2500));
        if how == "Escape" {
            press(&display, "Escape");
        } else {
            let pid = child.id().to_string();
            assert!(Command::new("kill")
                .args(["-INT", &pid])
                .status()
                .unwrap()
                .success());
        }
        let out = child.wait_with_output().unwrap();
        wait_line(&lines, "cut short", 5, &mut log);
        assert!(
            out.status.success(),
            "{how}: {:?}; stderr:\n{log}",
            out.status
        );
        assert!(log.contains("cut short after"), "{how}: {log}");
        let rec = dir.join("run.rec");
        assert!(rec.is_file(), "{how}: no recording");
        let left = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(left, 1, "{how}: a temporary file is left");
        let replay = Command::new(env!("CARGO_BIN_EXE_vesaray"))
            .args(["replay", "--speed", "instant", "--hold", "0"])
            .arg(&rec)
            .env("DISPLAY", &display)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&replay.stderr);
        assert!(replay.status.success(), "{how}: replay: {err}");
        assert!(err.contains("the recording was cut short"), "{how}: {err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
