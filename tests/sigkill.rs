//! SIGKILL at random moments of a render with five outputs (issue 28,
//! item 2): the scratch files are anonymous (`O_TMPFILE`) until they are
//! linked into place, so a kill leaves no temporary file, but for the
//! few system calls of the commit that replace an existing file (linked
//! beside it, exchanged, the old one unlinked), where one name can stay;
//! and every destination holds either its old bytes or its complete new
//! ones. The moments are drawn from a fixed seed.

#[allow(dead_code)]
mod common;

use std::fs;
use std::path::Path;
use std::process::Stdio;
use std::time::Instant;

/// The five outputs of the run.
const OUTPUTS: [(&str, &str); 5] = [
    ("--tga", "a.tga"),
    ("--png", "b.png"),
    ("--screen-png", "c.png"),
    ("--vram", "d.vram"),
    ("--dac", "e.dac"),
];

/// How many kills.
const KILLS: usize = 50;

/// The seed of the kill moments.
const SEED: u64 = 0x5167_4b11;

fn args() -> Vec<String> {
    let mut v = vec!["render".to_string(), "--plain".to_string()];
    for (option, name) in OUTPUTS {
        v.push(option.to_string());
        v.push(name.to_string());
    }
    v
}

fn old(name: &str) -> Vec<u8> {
    format!("old {name}").into_bytes()
}

#[test]
fn fifty_sigkills_leave_no_temporary_file_and_every_output_whole_or_old() {
    // The complete outputs, from a run left alone, and how long it takes.
    let fresh = common::scratch("fresh");
    let began = Instant::now();
    let o = common::bin()
        .current_dir(&fresh)
        .args(args())
        .stdout(Stdio::null())
        .output()
        .unwrap();
    let took = began.elapsed();
    assert!(o.status.success(), "{}", common::stderr(&o));
    let new: Vec<Vec<u8>> = OUTPUTS
        .iter()
        .map(|(_, n)| fs::read(fresh.join(n)).unwrap())
        .collect();
    let dir = common::scratch("kills");
    let mut rng = fastrand::Rng::with_seed(SEED);
    let (mut killed_running, mut kept_old, mut in_commit) = (0, 0, 0);
    for kill in 0..KILLS {
        for (_, n) in OUTPUTS {
            fs::write(dir.join(n), old(n)).unwrap();
        }
        let mut child = common::bin()
            .current_dir(&dir)
            .args(args())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Anywhere from the start to a little past the usual end.
        let at = took.mul_f64(rng.f64() * 1.2);
        std::thread::sleep(at);
        // SAFETY: a plain kill(2) of our own child, which is not reaped yet.
        unsafe { libc::kill(child.id() as i32, libc::SIGKILL) };
        let status = child.wait().unwrap();
        if status.code().is_none() {
            killed_running += 1;
        }
        let mut names = common::names(&dir);
        let mut want: Vec<String> = OUTPUTS.iter().map(|(_, n)| n.to_string()).collect();
        want.sort();
        // The one moment a name can stay: between the link of a
        // replacing file beside its destination and the unlink of what
        // the exchange swapped out (a few system calls of the commit).
        // Then it is one file, holding one output's old or new bytes.
        let temps: Vec<String> = names
            .iter()
            .filter(|n| n.starts_with(".vesaray-") && n.ends_with(".tmp"))
            .cloned()
            .collect();
        assert!(temps.len() <= 1, "kill {kill} at {at:?}: left {names:?}");
        if let Some(t) = temps.first() {
            let bytes = fs::read(dir.join(t)).unwrap();
            assert!(
                OUTPUTS
                    .iter()
                    .zip(&new)
                    .any(|((_, n), new)| bytes == old(n) || &bytes == new),
                "kill {kill} at {at:?}: {t} holds no output's old or new bytes"
            );
            fs::remove_file(dir.join(t)).unwrap();
            names.retain(|n| n != t);
            in_commit += 1;
        }
        assert_eq!(names, want, "kill {kill} at {at:?}: left {names:?}");
        for ((_, n), new) in OUTPUTS.iter().zip(&new) {
            let bytes = fs::read(dir.join(n)).unwrap();
            assert!(
                bytes == old(n) || &bytes == new,
                "kill {kill} at {at:?}: {n} is neither old nor whole"
            );
            kept_old += usize::from(bytes == old(n));
        }
    }
    // The moments reach into the run, not only past its end.
    assert!(
        killed_running > KILLS / 2,
        "{killed_running} of {KILLS} killed while running"
    );
    assert!(kept_old > 0);
    // Kills in the commit's window are rare (a few system calls in a run
    // of tens of milliseconds): most kills leave no name at all.
    assert!(
        in_commit <= KILLS / 10,
        "{in_commit} of {KILLS} left a name"
    );
    fs::remove_dir_all(dir).unwrap();
    fs::remove_dir_all(fresh).unwrap();
}

/// The file system of the scratch directories has `O_TMPFILE` (else the
/// test above proves only the named fallback's behaviour, which a kill
/// can leave behind).
#[test]
fn the_scratch_directory_has_o_tmpfile() {
    use std::os::unix::fs::OpenOptionsExt;
    let dir = common::scratch("otmpfile");
    let f = fs::OpenOptions::new()
        .write(true)
        .custom_flags(libc::O_TMPFILE)
        .open(&dir);
    assert!(f.is_ok(), "{:?}", f.err());
    assert!(Path::new("/proc/self/fd").is_dir());
}
