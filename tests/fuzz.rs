//! The fuzz suite (issue 11, item 13): seeded mutations of scene files and
//! recordings, most through the library in-process, some hundreds through
//! the `vesaray` binary, and every input of `tests/regressions/`.
//!
//! Each case must: not panic; be refused with exit status 2 and a short
//! one-line message naming the file (and line and column, or byte
//! offset) when it is bad input; leave nothing in the output directory
//! when it fails (no output, no temporary file), all its outputs when it
//! succeeds; stay within a memory bound (peak RSS, under an address-space
//! cap). See `fuzz/contract.rs`.
//!
//! The seed is fixed and printed; `VESARAY_FUZZ_SEED=N` runs another, and
//! `VESARAY_FUZZ_SCALE=X` multiplies the number of cases. A failing case's
//! bytes are saved under `target/tmp/fuzz-failures/` and their path printed.

#[path = "fuzz/child.rs"]
mod child;
#[path = "fuzz/contract.rs"]
mod contract;
#[path = "fuzz/mutate.rs"]
mod mutate;
#[path = "fuzz/recording.rs"]
mod recording;

use std::cell::Cell;
use std::ffi::OsStr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::{Once, OnceLock};
use std::time::Duration;

use contract::{check_run, names_offset, one_short_line, scene_message, Expect, Tally};
use mutate::Mutation;

use vesaray::live::cost::{MeteredRows, WorkSlot};
use vesaray::live::record::{replay, RecordReader, Recorder};
use vesaray::ray::raytrace::{ray_trace, Ending};
use vesaray::ray::trace::World;
use vesaray::ray::RaySvga;
use vesaray::run::output::PendingFile;
use vesaray::scene::Scene;
use vesaray::vesa::screen::capture_frame;
use vesaray::vesa::CardConfig;

/// The seed when `VESARAY_FUZZ_SEED` is not set.
const DEFAULT_SEED: u64 = 0x1994_0011;

/// Peak resident memory allowed to any run: a small scene or recording,
/// or the far-sphere scene (the target for it: under 64 MiB).
const MEMORY_BOUND: u64 = 64 << 20;

/// The engines a `render` case runs with, the default (fast path) most
/// often.
const ENGINES: &[&[&str]] = &[
    &[],
    &[],
    &[],
    &[],
    &[],
    &["--faithful"],
    &["--precision", "robust"],
    &["--precision", "f64"],
];

/// Time a run of the binary may take before it counts as hung.
const TIMEOUT: Duration = Duration::from_secs(20);

/// The outputs of a `render` case, written into its output directory.
const RENDER_OUTPUTS: [&str; 5] = ["o.tga", "o.png", "s.png", "o.vram", "o.dac"];

/// Not a test: the spawner of one `vesaray` run when the suite re-runs
/// its own binary to start a child (see `fuzz/child.rs`); otherwise
/// nothing.
#[test]
fn vesaray_child_spawner() {
    if let Some(job) = std::env::var_os(child::SPAWNER_ENV) {
        child::spawner(Path::new(&job));
    }
}

fn seed() -> u64 {
    match std::env::var("VESARAY_FUZZ_SEED") {
        Ok(s) => {
            let s = s.trim();
            match s.strip_prefix("0x") {
                Some(h) => u64::from_str_radix(h, 16),
                None => s.parse(),
            }
            .unwrap_or_else(|_| panic!("VESARAY_FUZZ_SEED={s:?} is not a number"))
        }
        Err(_) => DEFAULT_SEED,
    }
}

/// `n` scaled by `VESARAY_FUZZ_SCALE`.
fn cases(n: usize) -> usize {
    let scale: f64 = std::env::var("VESARAY_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    ((n as f64 * scale).round() as usize).max(1)
}

/// The generator of one test: the seed mixed with the test's own salt.
fn rng(salt: u64) -> fastrand::Rng {
    fastrand::Rng::with_seed(seed() ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

thread_local! {
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f`, catching a panic (its message as the error) without the
/// panic hook printing it; panics elsewhere print as usual.
fn no_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                default(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    r.map_err(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "(no message)".into());
        format!("panicked: {}", contract::clip(&msg, 300))
    })
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("fuzz-{name}-"))
        .tempdir_in(env!("CARGO_TARGET_TMPDIR"))
        .expect("scratch directory")
}

/// The scenes mutations start from: Figure 1, the fixtures' scenes and
/// `scenes/many-16.toml`.
fn scene_bases() -> &'static [(String, Vec<u8>)] {
    static BASES: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    BASES.get_or_init(|| {
        let mut paths = vec![repo("fixtures/ray1/ray1.toml"), repo("scenes/many-16.toml")];
        let mut fixtures: Vec<PathBuf> = std::fs::read_dir(repo("fixtures/scenes"))
            .expect("fixtures/scenes")
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension() == Some(OsStr::new("toml")))
            .collect();
        fixtures.sort();
        paths.extend(fixtures);
        paths
            .into_iter()
            .map(|p| {
                let bytes = std::fs::read(&p).unwrap();
                (p.file_name().unwrap().to_string_lossy().into_owned(), bytes)
            })
            .collect()
    })
}

/// Records `scene` with the library's `Recorder` (metered, as `play
/// --record` does) and returns the file's bytes.
fn record(scene: &Scene, card: CardConfig, ending: Ending) -> Vec<u8> {
    let dir = scratch("record");
    let path = dir.path().join("run.rec");
    let world: World<f32> = scene.world();
    let slot = WorkSlot::default();
    let file = PendingFile::create(&path).unwrap();
    let mut rec = Recorder::new(RaySvga::new(card), Some(file), card).with_work(slot.clone());
    let mut rows = MeteredRows::new(scene, &world, move |w| slot.set(Some(w)));
    let summary = ray_trace(&scene.render, &mut rows, &mut rec, &mut (), ending).unwrap();
    rec.finish(summary.colors_used).unwrap();
    std::fs::read(&path).unwrap()
}

/// The recordings mutations start from: three small ones made from the
/// format's description, and two real runs (Figure 1 to a file; Figure 1
/// interactive, grey, in mode 0x100 on a 512 KiB card).
fn recording_bases() -> &'static [(String, Vec<u8>)] {
    static BASES: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    BASES.get_or_init(|| {
        let mut v: Vec<(String, Vec<u8>)> = recording::synthetic()
            .into_iter()
            .map(|(n, b)| (n.to_string(), b))
            .collect();
        v.push((
            "fig1.rec".into(),
            record(&Scene::figure1(), CardConfig::default(), Ending::File),
        ));
        let mut grey = Scene::figure1();
        grey.render.mode = 0x100;
        grey.render.bw = true;
        v.push((
            "fig1-0x100-bw.rec".into(),
            record(&grey, CardConfig::new(512, 4).unwrap(), Ending::Interactive),
        ));
        v
    })
}

// ---------------------------------------------------------------------
// In-process checks.

/// A scene mutation through the library: `Scene::parse` (or
/// `Scene::load` of a file, for bytes that are not UTF-8); an error must
/// be one short line `FILE:LINE:COLUMN: ...`; an accepted scene must turn
/// into worlds without panicking.
fn scene_in_process(m: &Mutation, dir: &Path, case: usize) -> Result<(), String> {
    let lines = m.bytes.iter().filter(|&&b| b == b'\n').count() + 1;
    let (result, file) = match std::str::from_utf8(&m.bytes) {
        Ok(src) => {
            let file = format!("fuzz/case-{case}.toml");
            (no_panic(|| Scene::parse(src, &file))?, file)
        }
        Err(_) => {
            let path = dir.join(format!("case-{case}.toml"));
            std::fs::write(&path, &m.bytes).unwrap();
            let r = no_panic(|| Scene::load(&path))?;
            let _ = std::fs::remove_file(&path);
            (r, path.display().to_string())
        }
    };
    match result {
        Ok(scene) => {
            if m.must_reject {
                return Err("accepted a scene that is not UTF-8".into());
            }
            no_panic(|| {
                let _ = scene.world::<f32>();
                let _ = scene.world::<f64>();
                let _ = scene.render.resolution();
            })
        }
        Err(e) => scene_message(&e.to_string(), &file, lines),
    }
}

/// How the library took a recording.
enum Replayed {
    /// Read and played to the end.
    Accepted,
    /// Refused when read (the reader checks every record as it is
    /// reached, before it is played).
    ReadError(String),
}

/// A recording through the library as `replay --screen-png` takes it:
/// streamed from the reader, played on an emulated card, the last screen
/// captured.
fn replay_in_process(bytes: &[u8], path: &Path) -> Replayed {
    let mut reader = match RecordReader::new(bytes, path) {
        Ok(r) => r,
        Err(e) => return Replayed::ReadError(e.to_string()),
    };
    let mut svga = RaySvga::new(reader.card());
    if let Err(e) = replay(&mut reader, &mut svga, |_, _| {}, |_| false) {
        return Replayed::ReadError(e.to_string());
    }
    if let Some(capture) = svga.capture() {
        let frame = capture_frame(capture);
        let _ = frame.to_rgb();
    }
    Replayed::Accepted
}

/// A recording mutation through the library: no panic; impossible
/// records refused; a read error names the file and (past an intact
/// header) the byte offset, on one short line.
fn recording_in_process(m: &Mutation, case: usize) -> Result<(), String> {
    let path = PathBuf::from(format!("fuzz/case-{case}.rec"));
    let file = path.display().to_string();
    match no_panic(|| replay_in_process(&m.bytes, &path))? {
        Replayed::Accepted if m.must_reject => {
            Err("accepted a recording that must be refused".into())
        }
        Replayed::Accepted => Ok(()),
        Replayed::ReadError(msg) => {
            one_short_line(&msg, &file)?;
            if !msg.contains(&file) {
                return Err(format!("the error does not name the file: {msg:?}"));
            }
            if m.bytes.starts_with(&recording::MAGIC_AND_VERSION) && !names_offset(&msg) {
                return Err(format!("the error names no byte offset: {msg:?}"));
            }
            Ok(())
        }
    }
}

/// What a mutation test damages.
#[derive(Clone, Copy)]
enum Kind {
    /// Scene files, from [`scene_bases`].
    Scene,
    /// Recordings, from [`recording_bases`].
    Recording,
}

impl Kind {
    /// The well-formed inputs mutations start from.
    fn bases(self) -> &'static [(String, Vec<u8>)] {
        match self {
            Kind::Scene => scene_bases(),
            Kind::Recording => recording_bases(),
        }
    }

    /// The categories of its mutations.
    fn categories(self) -> &'static [&'static str] {
        match self {
            Kind::Scene => &mutate::SCENE_CATEGORIES,
            Kind::Recording => &mutate::RECORDING_CATEGORIES,
        }
    }

    /// A mutation of `base`.
    fn mutate(self, rng: &mut fastrand::Rng, base: &[u8]) -> Mutation {
        match self {
            Kind::Scene => mutate::scene(rng, base),
            Kind::Recording => mutate::recording(rng, base),
        }
    }

    /// The extension of its files.
    fn ext(self) -> &'static str {
        match self {
            Kind::Scene => "toml",
            Kind::Recording => "rec",
        }
    }
}

/// Any of `n` bases, all as likely.
fn any_base(rng: &mut fastrand::Rng, n: usize) -> usize {
    rng.usize(..n)
}

/// Test `test`: `n` (scaled) mutations of `kind`, drawn from the test's
/// generator (salted with `salt`), each of the base `pick` chooses, each
/// checked by `check` (which may draw from the generator too) and
/// tallied.
fn mutations(
    test: &'static str,
    salt: u64,
    kind: Kind,
    n: usize,
    pick: fn(&mut fastrand::Rng, usize) -> usize,
    mut check: impl FnMut(&mut fastrand::Rng, &Mutation, usize) -> Result<(), String>,
) {
    let mut rng = rng(salt);
    let bases = kind.bases();
    let mut tally = Tally::new(test, seed(), kind.categories());
    for case in 0..cases(n) {
        let (name, base) = &bases[pick(&mut rng, bases.len())];
        let m = kind.mutate(&mut rng, base);
        let r = check(&mut rng, &m, case);
        tally.record(
            m.category,
            case,
            &format!("{name}: {}", m.what),
            &m.bytes,
            kind.ext(),
            r,
        );
    }
    tally.finish();
}

#[test]
fn scene_mutations_in_process() {
    let dir = scratch("scene-lib");
    mutations(
        "scene_mutations_in_process",
        1,
        Kind::Scene,
        4000,
        any_base,
        |_, m, case| scene_in_process(m, dir.path(), case),
    );
}

#[test]
fn recording_mutations_in_process() {
    // The small recordings nine times as often as the real runs.
    let mostly_small = |rng: &mut fastrand::Rng, n: usize| {
        if rng.u8(0..10) == 0 {
            3 + rng.usize(..n - 3)
        } else {
            rng.usize(..3)
        }
    };
    mutations(
        "recording_mutations_in_process",
        2,
        Kind::Recording,
        2000,
        mostly_small,
        |_, m, case| recording_in_process(m, case),
    );
}

// ---------------------------------------------------------------------
// Through the binary.

/// How one input goes through the binary.
enum Command {
    /// `vesaray render FILE` with every output, and these options.
    Render(&'static [&'static str]),
    /// `vesaray replay FILE --screen-png`.
    Replay,
}

/// What a case's run may take.
#[derive(Clone, Copy)]
struct Limits {
    /// Wall-clock time before it counts as hung.
    timeout: Duration,
    /// Peak resident memory.
    max_rss: u64,
}

/// The limits of every fuzz case and regression.
const LIMITS: Limits = Limits {
    timeout: TIMEOUT,
    max_rss: MEMORY_BOUND,
};

/// The input of a run of the binary.
enum Input<'a> {
    /// These bytes, saved as a file in the case's directory.
    Bytes(&'a [u8]),
    /// A file that exists (a device, say).
    Existing(&'a Path),
}

/// Runs the binary on `input` (named `name`, in a fresh directory under
/// `scratch`) and checks the run against the contract.
fn through_binary(
    scratch: &Path,
    name: &str,
    input: Input,
    command: Command,
    must_reject: bool,
    must_accept: bool,
    limits: Limits,
) -> Result<(), String> {
    let case_dir = scratch.join(name.replace(['.', '/'], "-"));
    let (in_dir, out_dir) = (case_dir.join("in"), case_dir.join("out"));
    std::fs::create_dir_all(&in_dir).unwrap();
    std::fs::create_dir_all(&out_dir).unwrap();
    let (input, bytes) = match input {
        Input::Bytes(bytes) => {
            let path = in_dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            (path, bytes)
        }
        Input::Existing(path) => (path.to_path_buf(), &[][..]),
    };
    let (args, outputs): (Vec<&OsStr>, &[&str]) = match command {
        Command::Render(extra) => (
            vec![
                "render".as_ref(),
                input.as_os_str(),
                "--tga".as_ref(),
                "o.tga".as_ref(),
                "--png".as_ref(),
                "o.png".as_ref(),
                "--screen-png".as_ref(),
                "s.png".as_ref(),
                "--vram".as_ref(),
                "o.vram".as_ref(),
                "--dac".as_ref(),
                "o.dac".as_ref(),
            ]
            .into_iter()
            .chain(extra.iter().map(OsStr::new))
            .collect(),
            &RENDER_OUTPUTS,
        ),
        Command::Replay => (
            vec![
                "replay".as_ref(),
                input.as_os_str(),
                "--screen-png".as_ref(),
                "s.png".as_ref(),
            ],
            &["s.png"],
        ),
    };
    let outcome = child::run_vesaray(&args, &out_dir, &case_dir, limits.timeout);
    let needs_offset =
        matches!(command, Command::Replay) && bytes.starts_with(&recording::MAGIC_AND_VERSION);
    let r = check_run(
        &outcome,
        &Expect {
            input: &input,
            out_dir: &out_dir,
            outputs,
            must_reject,
            must_accept,
            needs_offset,
            max_rss: limits.max_rss,
        },
    );
    let _ = std::fs::remove_dir_all(&case_dir);
    r
}

/// Mutation `m` (case `case` of `kind`) through the binary, in `dir`.
fn mutation_through_binary(
    dir: &Path,
    kind: Kind,
    m: &Mutation,
    case: usize,
    command: Command,
) -> Result<(), String> {
    through_binary(
        dir,
        &format!("case-{case}.{}", kind.ext()),
        Input::Bytes(&m.bytes),
        command,
        m.must_reject,
        false,
        LIMITS,
    )
}

#[test]
fn scene_mutations_through_the_binary() {
    let dir = scratch("scene-bin");
    mutations(
        "scene_mutations_through_the_binary",
        3,
        Kind::Scene,
        400,
        any_base,
        |rng, m, case| {
            let engine = *rng.choice(ENGINES).unwrap();
            mutation_through_binary(dir.path(), Kind::Scene, m, case, Command::Render(engine))
        },
    );
}

#[test]
fn recording_mutations_through_the_binary() {
    let dir = scratch("rec-bin");
    mutations(
        "recording_mutations_through_the_binary",
        4,
        Kind::Recording,
        200,
        any_base,
        |_, m, case| mutation_through_binary(dir.path(), Kind::Recording, m, case, Command::Replay),
    );
}

// ---------------------------------------------------------------------
// tests/regressions/.

/// The files of `dir` with extension `toml` or `rec`, sorted.
fn inputs_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.is_file() && matches!(p.extension().and_then(OsStr::to_str), Some("toml" | "rec"))
        })
        .collect();
    v.sort();
    v
}

/// The regressions of one test: the inputs of a folder of
/// `tests/regressions/`, each one said in its README what it broke.
struct Regressions {
    /// The folder, under the repository.
    folder: &'static str,
    /// How many inputs it must hold at least.
    at_least: usize,
    /// The start of each input's row in the tally.
    label: &'static str,
    /// Whether each must succeed (or else be refused).
    valid: bool,
    /// What each run may take.
    limits: Limits,
    /// The extension of a failing input saved.
    ext: &'static str,
}

impl Regressions {
    /// Test `test`: every input through the binary, `replay` for a
    /// recording, `render` for a scene.
    fn run(self, test: &'static str) {
        let dir = scratch(test);
        let files = inputs_in(&repo(self.folder));
        assert!(
            files.len() >= self.at_least,
            "{}/ holds {} inputs",
            self.folder,
            files.len()
        );
        let readme = std::fs::read_to_string(repo("tests/regressions/README.md")).unwrap();
        let mut tally = Tally::new(test, seed(), &[]);
        for (i, path) in files.iter().enumerate() {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            assert!(
                readme.contains(&name),
                "tests/regressions/README.md does not say what {name} broke"
            );
            let bytes = std::fs::read(path).unwrap();
            let command = if name.ends_with(".rec") {
                Command::Replay
            } else {
                Command::Render(&[])
            };
            let r = through_binary(
                dir.path(),
                &name,
                Input::Bytes(&bytes),
                command,
                !self.valid,
                self.valid,
                self.limits,
            );
            let category: &'static str =
                Box::leak(format!("{}: {name}", self.label).into_boxed_str());
            tally.record(
                category,
                i,
                &path.display().to_string(),
                &bytes,
                self.ext,
                r,
            );
        }
        tally.finish();
    }
}

/// Every input that once broke something fails cleanly through the
/// binary: exit 2, the file named, nothing written, memory bounded.
#[test]
fn regressions_fail_cleanly() {
    Regressions {
        folder: "tests/regressions",
        at_least: 8,
        label: "regression",
        valid: false,
        limits: LIMITS,
        ext: "bin",
    }
    .run("regressions_fail_cleanly");
}

/// Valid scenes that once made the fast path's memory explode render,
/// within the memory bound.
#[test]
fn valid_regressions_render_in_bounded_memory() {
    Regressions {
        folder: "tests/regressions/valid",
        at_least: 1,
        label: "valid regression",
        valid: true,
        limits: Limits {
            timeout: Duration::from_secs(60),
            ..LIMITS
        },
        ext: "toml",
    }
    .run("valid_regressions_render_in_bounded_memory");
}

/// Endless devices as inputs: refused at once (the scene read is bounded,
/// a recording has no header), named, nothing written, memory bounded by
/// the scene-size limit rather than the device.
#[test]
fn endless_devices_fail_cleanly() {
    let dir = scratch("devices");
    let mut tally = Tally::new("endless_devices_fail_cleanly", seed(), &[]);
    let limits = Limits {
        // The scene read may hold up to its stated limit (64 MiB) before
        // it refuses.
        max_rss: 160 << 20,
        ..LIMITS
    };
    let mut case = 0;
    for device in ["/dev/zero", "/dev/urandom"] {
        for (command, what) in [
            (Command::Render(&[]), "render"),
            (Command::Replay, "replay"),
        ] {
            let path = Path::new(device);
            let r = through_binary(
                dir.path(),
                &format!("{what}{device}"),
                Input::Existing(path),
                command,
                true,
                false,
                limits,
            );
            let category: &'static str =
                Box::leak(format!("device: {what} {device}").into_boxed_str());
            tally.record(category, case, device, &[], "bin", r);
            case += 1;
        }
    }
    tally.finish();
}
