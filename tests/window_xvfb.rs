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

mod xwd;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn which(tool: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(tool))
        .find(|p| p.is_file())
}

/// Stops the X server we started when the test ends: SIGTERM, on which
/// Xvfb removes its lock file and socket (a killed one leaves both, and
/// the display numbers they hold run out over many runs), then SIGKILL
/// if it has not ended within two seconds.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        if let Ok(pid) = i32::try_from(self.0.id()) {
            // SAFETY: `kill` on the pid of our own child, not yet reaped.
            unsafe { libc::kill(pid, libc::SIGTERM) };
            let began = Instant::now();
            while began.elapsed() < Duration::from_secs(2) {
                if let Ok(Some(_)) = self.0.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Whether display `n` is held: its lock file names a process that
/// exists. A lock left by a server that was killed (its process gone) is
/// removed, with its socket, so that the number can be used again.
fn display_held(n: u32) -> bool {
    let lock = PathBuf::from(format!("/tmp/.X{n}-lock"));
    let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
    match std::fs::read_to_string(&lock) {
        Ok(text) => {
            let alive = text.trim().parse::<i32>().is_ok_and(|pid| {
                // SAFETY: signal 0 only asks whether the process exists.
                pid > 0
                    && (unsafe { libc::kill(pid, 0) } == 0
                        || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM))
            });
            if alive {
                return true;
            }
            let _ = std::fs::remove_file(&socket);
            std::fs::remove_file(&lock).is_err()
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => socket.exists(),
        Err(_) => true,
    }
}

/// One test at a time picks a display number and starts its server.
static STARTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn start_xvfb(xvfb: &Path, screen: &str) -> (Server, String) {
    let _one = STARTING.lock().unwrap_or_else(|e| e.into_inner());
    let base = 60 + (std::process::id() % 200);
    for n in base..base + 50 {
        if display_held(n) {
            continue;
        }
        let child = Command::new(xvfb)
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                screen,
                "-nolisten",
                "tcp",
                // Without it the server resets when its last client
                // closes, and a `play` started during the reset cannot
                // open the display (seen under load: XOpenDisplay failed).
                "-noreset",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb");
        let mut server = Server(child);
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let began = Instant::now();
        while began.elapsed() < Duration::from_secs(10) {
            if socket.exists() {
                return (server, format!(":{n}"));
            }
            if let Ok(Some(_)) = server.0.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        drop(server);
    }
    panic!("could not start Xvfb on any display");
}

/// Figure 1's screen: `ray1.vram` through `ray1.dac`, 6-bit values shown
/// as `(c << 2) | (c >> 4)`.
fn expected_screen() -> Vec<u32> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/ray1");
    let vram = std::fs::read(dir.join("ray1.vram")).unwrap();
    let dac = std::fs::read(dir.join("ray1.dac")).unwrap();
    let c = |v: u8| u32::from((v << 2) | (v >> 4));
    vram[..640 * 480]
        .iter()
        .map(|&i| {
            let e = &dac[3 * i as usize..3 * i as usize + 3];
            (c(e[0]) << 16) | (c(e[1]) << 8) | c(e[2])
        })
        .collect()
}

/// Xvfb and xwd, or `None` (and a loud notice) when the test is skipped.
fn tools() -> Option<(PathBuf, PathBuf)> {
    match (which("Xvfb"), which("xwd")) {
        (Some(xvfb), Some(xwd)) => Some((xvfb, xwd)),
        _ => {
            if std::env::var_os("VESARAY_REQUIRE_XVFB").is_some() {
                panic!("Xvfb and xwd are required (VESARAY_REQUIRE_XVFB is set)");
            }
            eprintln!();
            eprintln!("!!!!!!!! SKIPPED: the window test needs Xvfb and xwd !!!!!!!!");
            eprintln!("!!!!!!!! (apt-get install -y xvfb x11-apps; .ci/run does) !!!!!!!!");
            eprintln!();
            None
        }
    }
}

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
/// 128 + the signal.
fn play_record_stopped_by_a_signal_leaves_no_file(display: &str) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-xvfb-rec-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (signal, number) in [("TERM", 15), ("INT", 2)] {
        // At the 486DX-33's pace Figure 1 takes minutes.
        let mut child = Command::new(env!("CARGO_BIN_EXE_vesaray"))
            .args(["play", "--speed", "486dx33", "--record", "run.rec"])
            .env("DISPLAY", display)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("run vesaray play");
        let began = Instant::now();
        while std::fs::read_dir(&dir).unwrap().count() == 0 {
            assert!(
                began.elapsed() < Duration::from_secs(20),
                "no temporary file"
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

/// `picture` (`w` x `h`) with each pixel repeated `k` times across and
/// down.
fn doubled(picture: &[u32], w: usize, k: usize) -> Vec<u32> {
    let h = picture.len() / w;
    let mut out = Vec::with_capacity(w * h * k * k);
    for y in 0..h * k {
        for x in 0..w * k {
            out.push(picture[(y / k) * w + x / k]);
        }
    }
    out
}

/// The DOS screen after Figure 1, drawn here from the font crate and
/// the EGA palette of text mode 03h: `Colors used : 255`, an empty line,
/// `C:\>` and the cursor after it (scan lines 13-14), light grey on black.
fn expected_dos_screen() -> Vec<u32> {
    let grey = 0xAAAAAA;
    let mut lines = [[b' '; 80]; 25];
    lines[0][..17].copy_from_slice(b"Colors used : 255");
    lines[2][..4].copy_from_slice(b"C:\\>");
    let mut pixels = vec![0u32; 640 * 400];
    for (y, row) in pixels.chunks_exact_mut(640).enumerate() {
        for (x, p) in row.iter_mut().enumerate() {
            let (column, line) = (x / 8, y % 16);
            let byte = lines[y / 16][column];
            let glyph = font8x8::legacy::BASIC_LEGACY[byte as usize];
            let cursor = y / 16 == 2 && column == 4 && (13..=14).contains(&line);
            if cursor || glyph[line / 2] >> (x % 8) & 1 != 0 {
                *p = grey;
            }
        }
    }
    pixels
}

/// The window's id, name (title) and `WM_CLASS`, from xwininfo and xprop.
fn window_properties(display: &str) -> Option<(String, String)> {
    let tree = Command::new("xwininfo")
        .args(["-root", "-tree", "-display", display])
        .output()
        .ok()?;
    let tree = String::from_utf8_lossy(&tree.stdout);
    let id = tree
        .lines()
        .find(|l| l.contains("\"vesaray "))?
        .split_whitespace()
        .next()?
        .to_string();
    let props = Command::new("xprop")
        .args(["-display", display, "-id", &id, "WM_NAME", "WM_CLASS"])
        .output()
        .ok()?;
    let props = String::from_utf8_lossy(&props.stdout).to_string();
    let name = props
        .lines()
        .find(|l| l.starts_with("WM_NAME"))?
        .to_string();
    let class = props
        .lines()
        .find(|l| l.starts_with("WM_CLASS"))?
        .to_string();
    Some((name, class))
}

fn screenshot(xwd_tool: &Path, display: &str) -> xwd::Dump {
    let shot = Command::new(xwd_tool)
        .args(["-root", "-silent", "-display", display])
        .output()
        .expect("run xwd");
    assert!(shot.status.success(), "xwd failed");
    xwd::parse(&shot.stdout).expect("parse the xwd screenshot")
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
    std::thread::sleep(Duration::from_millis(700));
    let dump = screenshot(&xwd_tool, &display);
    let (name, _) = window_properties(&display).expect("the window and its properties");
    let dos = doubled(&expected_dos_screen(), 640, 2);
    let found = dump.find(&dos, 1280, 800);
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "exit status {:?}", out.status);
    assert!(String::from_utf8_lossy(&out.stdout).contains("Colors used : 255"));
    assert!(name.contains("| text mode 80x25 scale 2 |"), "{name}");
    match found {
        Some((x, y)) => eprintln!("the window shows the DOS screen doubled, at ({x}, {y})"),
        None => {
            let (cx, cy) = (
                dump.width.saturating_sub(1280) / 2,
                dump.height.saturating_sub(800) / 2,
            );
            panic!(
                "the screenshot does not show the DOS screen; {} of 1280x800 pixels differ at the centre",
                dump.differences(&dos, 1280, 800, cx, cy)
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
