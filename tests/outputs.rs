//! Output files of every command: none may be an input or another output
//! (exit 2, nothing written), a run's outputs are put into place together
//! or not at all, temporary files cannot be redirected and never stay
//! behind (errors and SIGINT, SIGTERM, SIGHUP, SIGQUIT), devices and
//! FIFOs are written in place, replaced files keep their permission bits.

mod common;

use std::fs;
use std::os::unix::fs::{symlink, FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use vesaray::live::record::Recorder;
use vesaray::ray::raytrace::{ray_trace, Ending};
use vesaray::ray::trace::World;
use vesaray::ray::RaySvga;
use vesaray::run::output::PendingFile;
use vesaray::scene::Scene;
use vesaray::vesa::CardConfig;

use common::{bin, fixture, names, run, stderr};

/// A fresh scratch directory for one test, holding a copy of Figure 1's
/// scene as `good.toml`.
fn scratch(name: &str) -> PathBuf {
    let dir = common::scratch(name);
    fs::copy(fixture("ray1/ray1.toml"), dir.join("good.toml")).unwrap();
    dir
}

/// Every name in `dir` with the file's bytes (none for what cannot be
/// read).
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names(dir)
        .into_iter()
        .map(|n| {
            let bytes = fs::read(dir.join(&n)).unwrap_or_default();
            (n, bytes)
        })
        .collect()
}

/// The command is refused with exit status 2 and a message containing
/// `message`; the directory holds exactly what it held before, byte for
/// byte.
fn assert_refused(dir: &Path, args: &[&str], message: &str) {
    let before = contents(dir);
    let o = run(dir, args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    assert!(
        stderr(&o).contains(message),
        "{args:?}: expected {message:?} in: {}",
        stderr(&o)
    );
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(before == contents(dir), "{args:?} changed the directory");
}

#[test]
fn render_refuses_to_write_over_its_scene() {
    let dir = scratch("render-scene");
    fs::hard_link(dir.join("good.toml"), dir.join("hard.toml")).unwrap();
    symlink("good.toml", dir.join("soft.toml")).unwrap();
    fs::create_dir(dir.join("sub")).unwrap();
    for (option, path, message) in [
        (
            "--tga",
            "good.toml",
            "--tga and the scene file both name good.toml",
        ),
        (
            "--png",
            "good.toml",
            "--png and the scene file both name good.toml",
        ),
        (
            "--screen-png",
            "./good.toml",
            "--screen-png and the scene file",
        ),
        ("--vram", "sub/../good.toml", "--vram and the scene file"),
        (
            "--dac",
            "hard.toml",
            "--dac and the scene file name the same file",
        ),
        ("--tga", "soft.toml", "--tga and the scene file"),
    ] {
        assert_refused(&dir, &["render", "good.toml", option, path], message);
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn outputs_that_are_one_file_are_refused() {
    let dir = scratch("two-outputs");
    fs::create_dir(dir.join("sub")).unwrap();
    let tga_png = |png: &str| {
        vec![
            "render".to_string(),
            "--tga".into(),
            "out.tga".into(),
            "--png".into(),
            png.into(),
        ]
    };
    let check = |args: Vec<String>, message: &str| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_refused(&dir, &args, message);
    };
    // New names.
    check(tga_png("./out.tga"), "--tga and --png name the same file");
    check(
        tga_png("sub/../out.tga"),
        "--tga and --png name the same file",
    );
    check(tga_png("out.tga"), "--tga and --png both name out.tga");
    // A dangling symbolic link to the new name.
    symlink("out.tga", dir.join("link.tga")).unwrap();
    check(tga_png("link.tga"), "--tga and --png name the same file");
    // Existing files, a symbolic link and a hard link to them.
    fs::write(dir.join("out.tga"), b"old").unwrap();
    fs::hard_link(dir.join("out.tga"), dir.join("hard.tga")).unwrap();
    check(tga_png("link.tga"), "--tga and --png name the same file");
    check(tga_png("hard.tga"), "--tga and --png name the same file");
    check(
        vec![
            "render".into(),
            "--vram".into(),
            "a.bin".into(),
            "--dac".into(),
            format!("{}/a.bin", dir.display()),
        ],
        "--vram and --dac name the same file",
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn palette_bench_and_play_refuse_to_write_over_their_scene() {
    let dir = scratch("commands");
    let small_sweep = [
        "--spreads",
        "7",
        "--searches",
        "3",
        "--sizes",
        "63",
        "--visibilities",
        "10",
    ];
    let mut palette = vec!["palette", "good.toml", "--sheet", "good.toml"];
    palette.extend(small_sweep);
    assert_refused(
        &dir,
        &palette,
        "--sheet and the scene file both name good.toml",
    );
    assert_refused(
        &dir,
        &[
            "bench",
            "good.toml",
            "--plot",
            "good.toml",
            "--runs",
            "1",
            "--paths",
            "fast",
        ],
        "--plot and the scene file both name good.toml",
    );
    fs::copy(dir.join("good.toml"), dir.join("second.toml")).unwrap();
    assert_refused(
        &dir,
        &[
            "bench",
            "good.toml",
            "second.toml",
            "--plot",
            "./second.toml",
            "--runs",
            "1",
            "--paths",
            "fast",
        ],
        "--plot and the scene file name the same file",
    );
    // Checked before the display is looked for: exit 2 without one.
    assert_refused(
        &dir,
        &["play", "good.toml", "--record", "good.toml"],
        "--record and the scene file both name good.toml",
    );
    fs::remove_dir_all(dir).unwrap();
}

/// Records Figure 1 into `path` with the library.
fn record(path: &Path) {
    let scene = Scene::figure1();
    let card = CardConfig::default();
    let world: World<f32> = scene.world();
    let file = PendingFile::create(path).unwrap();
    let mut rec = Recorder::new(RaySvga::new(card), Some(file), card);
    let summary = ray_trace(&scene.render, &mut &world, &mut rec, &mut (), Ending::File).unwrap();
    rec.finish(summary.colors_used).unwrap();
}

#[test]
fn replay_refuses_to_write_over_its_recording() {
    let dir = scratch("replay");
    record(&dir.join("r.rec"));
    fs::hard_link(dir.join("r.rec"), dir.join("same.rec")).unwrap();
    assert_refused(
        &dir,
        &["replay", "r.rec", "--screen-png", "r.rec"],
        "--screen-png and the recording both name r.rec",
    );
    assert_refused(
        &dir,
        &["replay", "r.rec", "--screen-png", "same.rec"],
        "--screen-png and the recording name the same file",
    );
    // And it still works.
    let o = run(&dir, &["replay", "r.rec", "--screen-png", "s.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("s.png").is_file());
    fs::remove_dir_all(dir).unwrap();
}

/// With the last of four outputs failing (ENOSPC from /dev/full, written
/// in place), the other three destinations keep their old bytes.
#[test]
fn a_failing_output_leaves_every_destination_as_it_was() {
    let dir = scratch("all-or-nothing");
    for name in ["a.tga", "b.png", "c.vram"] {
        fs::write(dir.join(name), b"old").unwrap();
    }
    // `render --tga a.tga` and `outputs` fails (exit 1, naming
    // /dev/full); each of `kept` keeps its old bytes, nothing is added.
    let fails = |outputs: &[&str], kept: &[&str]| {
        let o = run(&dir, &[&["render", "--tga", "a.tga"], outputs].concat());
        assert_eq!(o.status.code(), Some(1), "{outputs:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("/dev/full"), "{}", stderr(&o));
        for name in kept {
            assert_eq!(fs::read(dir.join(name)).unwrap(), b"old", "{name}");
        }
        assert_eq!(names(&dir), ["a.tga", "b.png", "c.vram", "good.toml"]);
    };
    fails(
        &["--png", "b.png", "--vram", "c.vram", "--dac", "/dev/full"],
        &["a.tga", "b.png", "c.vram"],
    );
    // The PNG failing (before the VRAM and DAC) is no different.
    fails(
        &["--png", "/dev/full", "--dac", "c.vram"],
        &["a.tga", "c.vram"],
    );
    assert!(fs::metadata("/dev/full")
        .unwrap()
        .file_type()
        .is_char_device());
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_255_byte_output_name_works() {
    let dir = scratch("long-name");
    for len in [236, 250, 255] {
        let name = "n".repeat(len - 4) + ".tga";
        let o = run(&dir, &["render", "--tga", &name]);
        assert!(o.status.success(), "{len}: {}", stderr(&o));
        assert_eq!(
            fs::read(dir.join(&name)).unwrap(),
            fs::read(fixture("ray1/ray1.tga")).unwrap()
        );
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn devices_and_fifos_are_written_in_place() {
    let dir = scratch("in-place");
    let null = fs::metadata("/dev/null").unwrap();
    let o = run(&dir, &["render", "--tga", "/dev/null", "--png", "x.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let after = fs::metadata("/dev/null").unwrap();
    assert!(after.file_type().is_char_device());
    assert_eq!((null.dev(), null.ino()), (after.dev(), after.ino()));
    assert_eq!(names(&dir), ["good.toml", "x.png"]);

    // A FIFO, read as the picture is written.
    let fifo = dir.join("pipe.tga");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::read(fifo).unwrap())
    };
    let o = run(&dir, &["render", "--tga", "pipe.tga"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(),
        "the FIFO was replaced"
    );
    assert_eq!(
        reader.join().unwrap(),
        fs::read(fixture("ray1/ray1.tga")).unwrap()
    );

    // Standard output on a pipe, through /dev/stdout.
    let o = bin()
        .current_dir(&dir)
        .args(["render", "--dac", "/dev/stdout"])
        .stdout(Stdio::piped())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let dac = fs::read(fixture("ray1/ray1.dac")).unwrap();
    assert_eq!(&o.stdout[..dac.len()], &dac[..]);
    assert_eq!(&o.stdout[dac.len()..], b"Colors used : 255\n");
    assert_eq!(names(&dir), ["good.toml", "pipe.tga", "x.png"]);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn replaced_files_keep_their_permission_bits_and_new_ones_follow_the_umask() {
    let dir = scratch("modes");
    let tga = dir.join("a.tga");
    fs::write(&tga, b"old").unwrap();
    fs::set_permissions(&tga, fs::Permissions::from_mode(0o640)).unwrap();
    let o = run(&dir, &["render", "--tga", "a.tga"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o7777;
    assert_eq!(mode(&tga), 0o640);
    assert_eq!(
        fs::read(&tga).unwrap(),
        fs::read(fixture("ray1/ray1.tga")).unwrap()
    );
    // A new file: 0666 less the umask.
    let o = Command::new("sh")
        .current_dir(&dir)
        .env_remove("DISPLAY")
        .args([
            "-c",
            &format!(
                "umask 026 && exec '{}' render --png new.png",
                env!("CARGO_BIN_EXE_vesaray")
            ),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(mode(&dir.join("new.png")), 0o640);
    fs::remove_dir_all(dir).unwrap();
}

/// Waits until the child has a file open in `dir`: its scratch files,
/// anonymous (`O_TMPFILE`, shown as `DIR/#INODE (deleted)`) or named.
fn wait_for_scratch(dir: &Path, child: &mut std::process::Child) {
    let began = Instant::now();
    let dir = fs::canonicalize(dir).unwrap();
    let fds = PathBuf::from(format!("/proc/{}/fd", child.id()));
    loop {
        let open_here = fs::read_dir(&fds)
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| fs::read_link(e.path()).is_ok_and(|target| target.starts_with(&dir)));
        if open_here {
            return;
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("vesaray ended ({status}) before its scratch files were opened");
        }
        assert!(
            began.elapsed() < Duration::from_secs(30),
            "no scratch file was opened"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A long render killed by each of the four signals: no temporary file
/// stays behind, the old destinations are untouched, exit 128 + signal.
#[test]
fn signals_leave_no_temporary_file() {
    let dir = scratch("signals");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/many-4096.toml");
    fs::write(dir.join("a.tga"), b"old").unwrap();
    for (name, number) in [("INT", 2), ("TERM", 15), ("HUP", 1), ("QUIT", 3)] {
        let before = names(&dir);
        let mut child = bin()
            .current_dir(&dir)
            .arg("render")
            .arg(&scene)
            .args([
                "--faithful",
                "--tga",
                "a.tga",
                "--png",
                "b.png",
                "--dac",
                "c.dac",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_scratch(&dir, &mut child);
        let sent = Command::new("kill")
            .args(["-s", name, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(128 + number),
            "SIG{name}: {:?}",
            o.status
        );
        assert_eq!(names(&dir), before, "SIG{name} left a temporary file");
        assert_eq!(fs::read(dir.join("a.tga")).unwrap(), b"old");
    }
    fs::remove_dir_all(dir).unwrap();
}
