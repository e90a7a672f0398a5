//! What the command-line tests share: the `vesaray` binary, the
//! fixtures, scratch directories and what a run printed.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The `vesaray` binary, without a display.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vesaray"));
    c.env_remove("DISPLAY");
    c
}

/// Runs `args` in `dir` without a display, stdin closed.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// `fixtures/PATH`.
pub fn fixture(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(path)
}

/// A fresh scratch directory for one test, named after the test file
/// and `name`.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "vesaray-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names in `dir`, sorted (temporary files included).
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// What the run wrote on standard error.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Records Figure 1 into `path` as `play --record` does (each row's 486
/// cost measured), ending as `ending` says.
#[allow(dead_code)] // not every test file records
pub fn record_figure1(path: &Path, ending: vesaray::ray::raytrace::Ending) {
    use vesaray::live::cost::{MeteredRows, WorkSlot};
    use vesaray::live::record::Recorder;
    use vesaray::ray::trace::World;
    let scene = vesaray::scene::Scene::figure1();
    let card = vesaray::vesa::CardConfig::default();
    let world: World<f32> = scene.world();
    let slot = WorkSlot::default();
    let file = vesaray::run::output::PendingFile::create(path).unwrap();
    let screen = vesaray::ray::RaySvga::new(card);
    let mut rec = Recorder::new(screen, Some(file), card).with_work(slot.clone());
    let mut rows = MeteredRows::new(&scene, &world, move |w| slot.set(Some(w)));
    let summary =
        vesaray::ray::raytrace::ray_trace(&scene.render, &mut rows, &mut rec, &mut (), ending)
            .unwrap();
    rec.finish(summary.colors_used).unwrap();
}
