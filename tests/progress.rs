//! Progress bars: on a terminal's stderr for long work, and nothing at
//! all when stderr is a file or a pipe (what it got before the bars).

#[allow(dead_code)]
mod common;

use std::fs;
use std::io::Read;
use std::os::fd::{FromRawFd, OwnedFd};
use std::process::{Command, Stdio};

use common::{bin, fixture, run, scratch, stderr};

fn scene(name: &str) -> String {
    format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Long runs with stderr a pipe: stderr is exactly what it was without
/// progress bars (nothing, or the one line that says no file was
/// written), stdout the usual result.
#[test]
fn piped_stderr_gets_no_progress() {
    let dir = scratch("piped");
    let many = scene("many-1024.toml");
    let fig = fixture("ray1/ray1.toml");
    let fig = fig.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["render", "--plain", &many, "--tga", "m.tga"], ""),
        (
            &["render", "--plain", &many],
            "vesaray: wrote no file; name one with --tga FILE, --png FILE, --screen-png FILE, \
             --vram FILE, --dac FILE or --gif FILE\n",
        ),
        (&["inspect", "--plain", &many, "320", "240"], ""),
        (
            &[
                "palette",
                "--spreads",
                "7",
                "--searches",
                "3",
                "--sizes",
                "63",
            ],
            "",
        ),
        // bench's bar is shown from the start, however short the run.
        (&["bench", "--paths", "fast", "--runs", "1", fig], ""),
    ];
    for (args, expected) in cases {
        let out = run(&dir, args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        assert_eq!(stderr(&out), expected, "{args:?}");
        assert!(!out.stdout.is_empty(), "{args:?}");
    }
    fs::remove_dir_all(dir).unwrap();
}

/// A pseudo-terminal: (the side the test reads, the side the child
/// writes its stderr to).
fn pty() -> (fs::File, OwnedFd) {
    let (mut master, mut slave) = (-1, -1);
    // SAFETY: openpty writes two new descriptors, owned from here on.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: both descriptors are open and owned by nobody else.
    unsafe { (fs::File::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) }
}

/// What `cmd` writes to a terminal on stderr, and its stdout.
fn on_a_terminal(mut cmd: Command) -> (String, String) {
    let (mut master, slave) = pty();
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::from(slave))
        .spawn()
        .unwrap();
    // The child holds the only copy of the slave now: reading the
    // master ends (EIO) when the child exits.
    drop(cmd);
    let reader = std::thread::spawn(move || {
        let mut seen = Vec::new();
        let mut buf = [0u8; 4096];
        while let Ok(n) = master.read(&mut buf) {
            if n == 0 {
                break;
            }
            seen.extend_from_slice(&buf[..n]);
        }
        String::from_utf8_lossy(&seen).into_owned()
    });
    let mut stdout = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    assert!(child.wait().unwrap().success());
    (reader.join().unwrap(), stdout)
}

/// `bench` says on a terminal, before it starts, how long it will take.
#[test]
fn bench_says_how_long_it_will_take() {
    let dir = scratch("bench-tty");
    let mut cmd = bin();
    cmd.current_dir(&dir).args(["bench", "--quick"]);
    let (terminal, stdout) = on_a_terminal(cmd);
    let said = "bench: 4 measurements (1 scene(s) x 4 path(s)), each at most 3 runs \
                and no new run after 0.5 s: about ";
    let at = terminal
        .find(said)
        .unwrap_or_else(|| panic!("{terminal:?}"));
    // A number of seconds, from the prediction's own timed runs.
    let rest = &terminal[at + said.len()..];
    let seconds: f64 = rest
        .split(" s")
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no time in {rest:?}"));
    assert!(seconds > 0.0, "{rest:?}");
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("figure1 ")).count(),
        4
    );
    fs::remove_dir_all(dir).unwrap();
}

/// A run of a few seconds with stderr a terminal shows a bar of rows,
/// then clears it; stdout is unchanged.
#[test]
fn a_terminal_shows_the_bar_and_clears_it() {
    let dir = scratch("tty");
    let mut cmd = bin();
    cmd.current_dir(&dir).args([
        "render",
        "--plain",
        &scene("many-1024.toml"),
        "--tga",
        "m.tga",
    ]);
    let (terminal, stdout) = on_a_terminal(cmd);
    assert_eq!(stdout, "Colors used : 255\n");
    assert!(terminal.contains("render ["), "{terminal:?}");
    assert!(terminal.contains("/480 rows"), "{terminal:?}");
    // Cleared at the end: the last thing written erases the line.
    assert!(
        terminal.trim_end_matches('\r').ends_with("\x1b[2K"),
        "{terminal:?}"
    );
    fs::remove_dir_all(dir).unwrap();
}
