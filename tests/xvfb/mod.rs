//! What the window tests share: Xvfb started and stopped, the tools
//! found, screenshots and window properties read, the expected screens.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::xwd;

pub fn which(tool: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(tool))
        .find(|p| p.is_file())
}

/// Stops the X server we started when the test ends: SIGTERM, on which
/// Xvfb removes its lock file and socket (a killed one leaves both, and
/// the display numbers they hold run out over many runs), then SIGKILL
/// if it has not ended within two seconds.
pub struct Server(Child);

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
pub fn display_held(n: u32) -> bool {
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
pub static STARTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn start_xvfb(xvfb: &Path, screen: &str) -> (Server, String) {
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
pub fn expected_screen() -> Vec<u32> {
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
pub fn tools() -> Option<(PathBuf, PathBuf)> {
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

/// `picture` (`w` x `h`) with each pixel repeated `k` times across and
/// down.
pub fn doubled(picture: &[u32], w: usize, k: usize) -> Vec<u32> {
    let h = picture.len() / w;
    let mut out = Vec::with_capacity(w * h * k * k);
    for y in 0..h * k {
        for x in 0..w * k {
            out.push(picture[(y / k) * w + x / k]);
        }
    }
    out
}

/// The DOS screen after Figure 1, drawn here from the VGA font's own
/// glyph bits (`codepage437`'s CP437.F16, most significant bit leftmost)
/// in 9x16 cells and the EGA palette of text mode 03h: `Colors used :
/// 255`, an empty line, `C:\>` and, when `cursor`, the cursor after it
/// (scan lines 13-14, all 9 dots), light grey on black: 720x400.
pub fn expected_dos_screen(cursor: bool) -> Vec<u32> {
    let grey = 0xAAAAAA;
    let font = codepage437::raw::CP437_F16;
    let mut lines = [[b' '; 80]; 25];
    lines[0][..17].copy_from_slice(b"Colors used : 255");
    lines[2][..4].copy_from_slice(b"C:\\>");
    let mut pixels = vec![0u32; 720 * 400];
    for (y, row) in pixels.chunks_exact_mut(720).enumerate() {
        for (x, p) in row.iter_mut().enumerate() {
            let (column, dot, line) = (x / 9, x % 9, y % 16);
            let byte = lines[y / 16][column];
            let bits = font[usize::from(byte) * 16 + line];
            // No line-drawing glyph here: the 9th dot is background.
            let on = dot < 8 && bits >> (7 - dot) & 1 != 0;
            let at_cursor = cursor && y / 16 == 2 && column == 4 && (13..=14).contains(&line);
            if on || at_cursor {
                *p = grey;
            }
        }
    }
    pixels
}

/// `picture` (`w` wide) with its lines stretched to `lines`, each shown
/// line the nearest screen line before it (as a 4:3 monitor, and DOSBox's
/// aspect=true: 400 lines on 480, each 5 as 6).
pub fn stretched(picture: &[u32], w: usize, lines: usize) -> Vec<u32> {
    let h = picture.len() / w;
    (0..lines)
        .flat_map(|y| {
            let row = y * h / lines;
            picture[row * w..(row + 1) * w].iter().copied()
        })
        .collect()
}

/// The id of the window whose title starts with `vesaray`, by xdotool.
pub fn window_id(display: &str) -> Option<String> {
    let out = Command::new("xdotool")
        .args(["search", "--name", "^vesaray "])
        .env("DISPLAY", display)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines().next().map(str::to_string)
}

/// Presses and releases `key` (an X keysym name: `space`, `F11`,
/// `Escape`) in the vesaray window, focused first, through XTEST; held
/// for 0.15 s, so that the window sees it down between two frames.
pub fn press(display: &str, key: &str) {
    let id = window_id(display).expect("the vesaray window");
    let status = Command::new("xdotool")
        .args([
            "windowfocus",
            &id,
            "sleep",
            "0.1",
            "keydown",
            key,
            "sleep",
            "0.15",
            "keyup",
            key,
        ])
        .env("DISPLAY", display)
        .status()
        .expect("run xdotool (apt-get install -y xdotool; .ci/run does)");
    assert!(status.success(), "xdotool key {key}");
}

/// The title of the vesaray window now.
pub fn title(display: &str) -> String {
    window_properties(display)
        .map(|(name, _)| name)
        .unwrap_or_default()
}

/// The window's id, name (title) and `WM_CLASS`, from xwininfo and xprop.
pub fn window_properties(display: &str) -> Option<(String, String)> {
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

pub fn screenshot(xwd_tool: &Path, display: &str) -> xwd::Dump {
    let shot = Command::new(xwd_tool)
        .args(["-root", "-silent", "-display", display])
        .output()
        .expect("run xwd");
    assert!(shot.status.success(), "xwd failed");
    xwd::parse(&shot.stdout).expect("parse the xwd screenshot")
}
