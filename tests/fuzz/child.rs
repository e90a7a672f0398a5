//! Runs the `vesaray` binary as a child process under resource limits and
//! reports how it ended: exit status or signal, its output, its peak
//! resident memory (`ru_maxrss` from `wait4`) and whether it was killed
//! for taking too long.
//!
//! Two limits: an address-space cap (`RLIMIT_AS`, set by the spawner and
//! inherited by the child) that stops a runaway child before it takes the machine's
//! memory, and the peak resident set, measured, that the checks compare
//! with the contract's bound.

use std::fs::File;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The address space a child may reserve: far above any bound the checks
/// assert (threads reserve stacks and malloc arenas), far below what
/// would hurt the machine.
pub const ADDRESS_SPACE_CAP: u64 = 1 << 30;

/// How a child run ended.
#[derive(Debug)]
pub struct Outcome {
    /// The exit status, if it exited.
    pub code: Option<i32>,
    /// The signal that ended it, if one did.
    pub signal: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// Peak resident memory in bytes.
    pub max_rss: u64,
    /// Killed for running longer than the time limit.
    pub timed_out: bool,
    /// Wall-clock run time.
    pub elapsed: Duration,
}

impl Outcome {
    /// One line saying how the run ended, for failure messages.
    pub fn describe(&self) -> String {
        format!(
            "exit {:?}, signal {:?}, {} KiB peak RSS{}, {:.2} s; stdout: {}; stderr: {}",
            self.code,
            self.signal,
            self.max_rss / 1024,
            if self.timed_out { ", TIMED OUT" } else { "" },
            self.elapsed.as_secs_f64(),
            crate::contract::clip(self.stdout.trim_end(), 100),
            crate::contract::clip(self.stderr.trim_end(), 300)
        )
    }
}

/// The environment variable that turns a run of this test binary into
/// the spawner of one child (see [`spawner`]).
pub const SPAWNER_ENV: &str = "VESARAY_FUZZ_SPAWNER";

/// The test (in this binary) that is the spawner when [`SPAWNER_ENV`] is set.
pub const SPAWNER_TEST: &str = "vesaray_child_spawner";

/// Runs `vesaray ARGS` in `cwd`, its standard output and error going to
/// files in `logs`, killed after `timeout`.
///
/// The child is started by a fresh run of this test binary (the
/// spawner), not by this process: Linux counts the RSS of the process
/// that forks into the child's `ru_maxrss`, and this process holds the
/// fuzz cases' inputs, so it would measure itself. A freshly started
/// test binary is a few MiB.
pub fn run_vesaray(
    args: &[&std::ffi::OsStr],
    cwd: &Path,
    logs: &Path,
    timeout: Duration,
) -> Outcome {
    use std::os::unix::ffi::OsStrExt;
    let out_path = logs.join("stdout");
    let err_path = logs.join("stderr");
    let result_path = logs.join("result");
    let job_path = logs.join("job");
    let mut job = Vec::new();
    for a in [
        out_path.as_os_str(),
        err_path.as_os_str(),
        result_path.as_os_str(),
    ]
    .into_iter()
    .chain(args.iter().copied())
    {
        job.extend_from_slice(a.as_bytes());
        job.push(0);
    }
    std::fs::write(&job_path, job).expect("job file");
    let helper = Command::new(std::env::current_exe().expect("the test binary"))
        .args([
            "--exact",
            SPAWNER_TEST,
            "--nocapture",
            "--test-threads=1",
            "-q",
        ])
        .env(SPAWNER_ENV, &job_path)
        .env("VESARAY_FUZZ_TIMEOUT_MS", timeout.as_millis().to_string())
        .current_dir(cwd)
        .output()
        .expect("running the spawner");
    let result = std::fs::read_to_string(&result_path).unwrap_or_else(|_| {
        panic!(
            "the spawner failed ({}): {}{}",
            helper.status,
            String::from_utf8_lossy(&helper.stdout),
            String::from_utf8_lossy(&helper.stderr)
        )
    });
    let f: Vec<i64> = result
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    let read =
        |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
    Outcome {
        code: (f[0] >= 0).then_some(f[0] as i32),
        signal: (f[1] >= 0).then_some(f[1] as i32),
        stdout: read(&out_path),
        stderr: read(&err_path),
        max_rss: f[2] as u64,
        timed_out: f[3] != 0,
        elapsed: Duration::from_micros(f[4] as u64),
    }
}

/// The spawner, run in a fresh process of this test binary: caps its own
/// address space at [`ADDRESS_SPACE_CAP`] (the child inherits the limit),
/// starts `vesaray` with the job's arguments, waits for it with `wait4`
/// (killing it after the timeout) and writes exit status, signal, peak
/// RSS in bytes, whether it timed out and the run time in microseconds.
pub fn spawner(job_path: &Path) {
    use std::os::unix::ffi::OsStrExt;
    let job = std::fs::read(job_path).expect("job file");
    let mut parts = job
        .split(|&b| b == 0)
        .filter(|p| !p.is_empty())
        .map(|p| std::path::PathBuf::from(std::ffi::OsStr::from_bytes(p)));
    let (out_path, err_path, result_path) = (
        parts.next().unwrap(),
        parts.next().unwrap(),
        parts.next().unwrap(),
    );
    let args: Vec<_> = parts.collect();
    let timeout = Duration::from_millis(
        std::env::var("VESARAY_FUZZ_TIMEOUT_MS")
            .unwrap()
            .parse()
            .unwrap(),
    );
    let cap = libc::rlimit {
        rlim_cur: ADDRESS_SPACE_CAP as libc::rlim_t,
        rlim_max: ADDRESS_SPACE_CAP as libc::rlim_t,
    };
    // SAFETY: setrlimit reads a valid rlimit.
    assert_eq!(
        unsafe { libc::setrlimit(libc::RLIMIT_AS, &cap) },
        0,
        "setrlimit"
    );
    let start = Instant::now();
    let child = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(&args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove(SPAWNER_ENV)
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::null())
        .stdout(File::create(&out_path).expect("stdout log"))
        .stderr(File::create(&err_path).expect("stderr log"))
        .spawn()
        .expect("spawning vesaray");
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: a zeroed rusage is a valid value for wait4 to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let mut timed_out = false;
    let mut pause = Duration::from_micros(200);
    loop {
        // SAFETY: status and usage are valid for writes; pid is our child,
        // which nothing else waits for (the `Child` is never waited).
        let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if r == pid {
            break;
        }
        assert!(r == 0, "wait4: {}", std::io::Error::last_os_error());
        if !timed_out && start.elapsed() > timeout {
            timed_out = true;
            // SAFETY: pid is our child, not yet reaped.
            unsafe { libc::kill(pid, libc::SIGKILL) };
        }
        std::thread::sleep(pause);
        pause = (pause * 2).min(Duration::from_millis(5));
    }
    let elapsed = start.elapsed();
    drop(child);
    let (code, signal) = if libc::WIFEXITED(status) {
        (libc::WEXITSTATUS(status), -1)
    } else if libc::WIFSIGNALED(status) {
        (-1, libc::WTERMSIG(status))
    } else {
        (-1, -1)
    };
    // Linux reports ru_maxrss in KiB.
    let result = format!(
        "{code} {signal} {} {} {}\n",
        usage.ru_maxrss as u64 * 1024,
        timed_out as u8,
        elapsed.as_micros()
    );
    std::fs::write(result_path, result).expect("result file");
}
