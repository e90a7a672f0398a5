//! Standard output that cannot be written: every command that prints
//! ends quietly with exit status 0 when its reader has gone (a closed
//! pipe, as `| head -1` leaves it), and with exit status 1 and one line
//! `vesaray: writing to standard output: No space left on device` on a
//! full device. Never a panic.

#[allow(dead_code)]
mod common;

use std::fs::{self, File};
use std::path::Path;
use std::process::{Output, Stdio};

use vesaray::live::cost::{MeteredRows, WorkSlot};
use vesaray::live::record::Recorder;
use vesaray::ray::raytrace::{ray_trace, Ending};
use vesaray::ray::trace::World;
use vesaray::ray::RaySvga;
use vesaray::run::output::PendingFile;
use vesaray::scene::Scene;
use vesaray::vesa::CardConfig;

use common::{bin, fixture, scratch, stderr};

/// Runs `args` in `dir` with standard output `stdout`, stdin closed.
fn with_stdout(dir: &Path, args: &[&str], stdout: impl Into<Stdio>) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// Runs `args` in `dir` with standard output the write end of a pipe
/// whose read end is already closed: the first write fails with EPIPE.
fn with_closed_pipe(dir: &Path, args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    with_stdout(dir, args, writer)
}

/// Runs `args` in `dir` with standard output `/dev/full`: every write
/// fails with ENOSPC.
fn with_full_device(dir: &Path, args: &[&str]) -> Output {
    let full = File::options().write(true).open("/dev/full").unwrap();
    with_stdout(dir, args, full)
}

/// Both failures of standard output for one command line.
fn check(name: &str, args: &[&str]) {
    let dir = scratch(name);
    let o = with_closed_pipe(&dir, args);
    assert_eq!(o.status.code(), Some(0), "{args:?} | head: {}", stderr(&o));
    assert_eq!(stderr(&o), "", "{args:?} | head: nothing on stderr");

    let o = with_full_device(&dir, args);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{args:?} > /dev/full: {}",
        stderr(&o)
    );
    assert_eq!(
        stderr(&o),
        "vesaray: writing to standard output: No space left on device\n",
        "{args:?} > /dev/full"
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn render_to_a_closed_or_full_stdout() {
    check("render", &["render"]);
    check(
        "render-faithful",
        &["render", "--faithful", "--mode", "0x100"],
    );
}

#[test]
fn modes_to_a_closed_or_full_stdout() {
    check("modes", &["modes"]);
    check("modes-json", &["modes", "--json"]);
}

#[test]
fn testcard_to_a_closed_or_full_stdout() {
    check("testcard", &["testcard", "--mode", "0x100"]);
}

#[test]
fn bench_to_a_closed_or_full_stdout() {
    let scene = fixture("ray1/ray1.toml");
    let scene = scene.to_str().unwrap();
    let table = ["bench", "--paths", "fast,f64", "--runs", "1", scene];
    check("bench", &table);
    let json = ["bench", "--paths", "fast", "--runs", "1", "--json", scene];
    check("bench-json", &json);
    let sweep = ["bench", "--paths", "fast", "--sweep", scene];
    check("bench-sweep", &sweep);
}

#[test]
fn bench_with_a_plot_writes_it_though_stdout_is_closed() {
    let dir = scratch("bench-plot");
    let scene = fixture("ray1/ray1.toml");
    let args = [
        "bench",
        "--paths",
        "fast",
        "--runs",
        "1",
        "--plot",
        "plot.png",
        scene.to_str().unwrap(),
    ];
    let o = with_closed_pipe(&dir, &args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    let plot = image::open(dir.join("plot.png")).unwrap();
    assert_eq!(
        (plot.width(), plot.height()),
        vesaray::study::bench::plot_size(1)
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn inspect_and_palette_to_a_closed_or_full_stdout() {
    check("inspect", &["inspect", "320", "240"]);
    check("inspect-json", &["inspect", "--json", "320", "240"]);
    let one = [
        "palette",
        "--spreads",
        "0",
        "--searches",
        "1",
        "--sizes",
        "63",
        "--visibilities",
        "10",
    ];
    check("palette", &one);
}

#[test]
fn replay_to_a_closed_or_full_stdout() {
    let dir = scratch("replay-recording");
    let rec = dir.join("fig1.rec");
    let scene = Scene::figure1();
    let card = CardConfig::default();
    let world: World<f32> = scene.world();
    let slot = WorkSlot::default();
    let file = PendingFile::create(&rec).unwrap();
    let mut recorder = Recorder::new(RaySvga::new(card), Some(file), card).with_work(slot.clone());
    let mut rows = MeteredRows::new(&scene, &world, move |w| slot.set(Some(w)));
    let summary = ray_trace(
        &scene.render,
        &mut rows,
        &mut recorder,
        &mut (),
        Ending::File,
    )
    .unwrap();
    recorder.finish(summary.colors_used).unwrap();
    let png = dir.join("screen.png");
    check(
        "replay",
        &[
            "replay",
            rec.to_str().unwrap(),
            "--screen-png",
            png.to_str().unwrap(),
        ],
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_good_run_still_prints_everything() {
    let o = bin()
        .args(["testcard", "--mode", "0x100"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "Test card in mode 0x100 (640x400, 256 colours): 4 window moves\n"
    );
}

/// Runs `args` in `dir` with standard error on `stderr` (stdout piped).
fn with_stderr(dir: &Path, args: &[&str], stderr: impl Into<Stdio>) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(stderr)
        .output()
        .unwrap()
}

/// A standard error that cannot be written to (full, or a closed pipe)
/// drops the messages: the run ends with the status it would have had,
/// never with a panic (101, as `eprintln!` gave).
#[test]
fn messages_to_a_full_or_closed_stderr_are_dropped() {
    let dir = scratch("stderr-full");
    let full = || File::options().write(true).open("/dev/full").unwrap();
    let closed = || {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        writer
    };
    // The default command writes ray1.tga and says so on stderr.
    let o = with_stderr(&dir, &[], full());
    assert_eq!(o.status.code(), Some(0), "default command, 2>/dev/full");
    assert!(dir.join("ray1.tga").is_file());
    let colors_line = o.stdout;
    assert!(colors_line.starts_with(b"Colors used : "));
    // render with no output file says on stderr that it wrote none.
    let o = with_stderr(&dir, &["render"], closed());
    assert_eq!(o.status.code(), Some(0), "render, 2>&- (closed pipe)");
    assert_eq!(o.stdout, colors_line, "the same run's stdout");
    // An error's message is dropped; its exit status stays.
    let o = with_stderr(&dir, &["render", "no-such-scene.toml"], full());
    assert_eq!(o.status.code(), Some(1), "missing scene, 2>/dev/full");
    fs::remove_dir_all(dir).unwrap();
}

/// The help and the version are data on standard output like any other:
/// a full stdout is exit 1, a closed pipe exit 0 and quiet.
#[test]
fn help_and_version_to_a_closed_or_full_stdout() {
    check("help", &["--help"]);
    check("help-word", &["help"]);
    check("help-render", &["render", "--help"]);
    check("version", &["--version"]);
}
