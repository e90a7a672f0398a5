//! Recordings round-trip: replaying a recorded run gives the same video
//! memory and DAC, byte for byte; `vesaray replay --screen-png` shows it.

#[allow(dead_code)]
mod common;

use std::path::Path;
use std::process::Command;

use vesaray::live::cost::MeteredRows;
use vesaray::live::record::{replay, Event, RecordReader, Recorder, Recording};
use vesaray::ray::raytrace::{ray_trace, Ending};
use vesaray::ray::trace::World;
use vesaray::ray::{Call, RaySvga};
use vesaray::run::output::PendingFile;
use vesaray::scene::Scene;
use vesaray::vesa::CardConfig;

/// A file of `fixtures/ray1`.
fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(common::fixture(&format!("ray1/{name}"))).unwrap()
}

/// Records Figure 1 (metered, as `play` does) into `path`; returns the
/// recorded run's screen at `VESA_Close`.
fn record(scene: &Scene, card: CardConfig, path: &Path, ending: Ending) -> (Vec<u8>, Vec<u8>) {
    let world: World<f32> = scene.world();
    let slot = vesaray::live::cost::WorkSlot::default();
    let file = PendingFile::create(path).unwrap();
    let mut rec = Recorder::new(RaySvga::new(card), Some(file), card).with_work(slot.clone());
    let mut rows = MeteredRows::new(scene, &world, move |w| slot.set(Some(w)));
    let summary = ray_trace(&scene.render, &mut rows, &mut rec, &mut (), ending).unwrap();
    let svga = rec.finish(summary.colors_used).unwrap();
    let cap = svga.capture().unwrap();
    (
        cap.vram.clone(),
        cap.dac.iter().flatten().copied().collect(),
    )
}

fn replayed(path: &Path) -> (Vec<u8>, Vec<u8>, Option<u32>) {
    let mut reader = RecordReader::open(path).unwrap();
    let mut svga = RaySvga::new(reader.card());
    let colors = replay(&mut reader, &mut svga, |_, _| {}, |_| false).unwrap();
    let cap = svga.capture().unwrap();
    (
        cap.vram.clone(),
        cap.dac.iter().flatten().copied().collect(),
        colors,
    )
}

#[test]
fn figure1_recording_replays_to_the_same_vram_and_dac() {
    let dir = common::scratch("fig1");
    let path = dir.join("fig1.rec");
    let (vram, dac) = record(
        &Scene::figure1(),
        CardConfig::default(),
        &path,
        Ending::File,
    );
    assert_eq!(vram, fixture("ray1.vram"));
    assert_eq!(dac, fixture("ray1.dac"));
    let (v2, d2, colors) = replayed(&path);
    assert_eq!(v2, vram);
    assert_eq!(d2, dac);
    assert_eq!(colors, Some(255));

    let recording = Recording::load(&path).unwrap();
    let costs = recording
        .events
        .iter()
        .filter(|e| matches!(e, Event::Cost(_)))
        .count();
    assert_eq!(costs, 480);
    assert_eq!(recording.traced_rows(), 480);

    // The command line: the last screen as PNG, headless.
    let png = dir.join("s.png");
    let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(["replay"])
        .arg(&path)
        .arg("--screen-png")
        .arg(&png)
        .env_remove("DISPLAY")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout), "Colors used : 255\n");
    let img = image::open(&png).unwrap().to_rgb8();
    let c = |v: u8| (v << 2) | (v >> 4);
    for (k, p) in img.pixels().enumerate() {
        let i = vram[k] as usize;
        assert_eq!(p.0, [c(dac[3 * i]), c(dac[3 * i + 1]), c(dac[3 * i + 2])]);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn interactive_run_in_another_mode_round_trips() {
    let dir = common::scratch("bw");
    let path = dir.join("bw.rec");
    let mut scene = Scene::figure1();
    scene.render.mode = 0x100;
    scene.render.bw = true;
    let card = CardConfig::new(512, 4).unwrap();
    let (vram, dac) = record(&scene, card, &path, Ending::Interactive);
    let (v2, d2, colors) = replayed(&path);
    assert_eq!((v2, d2), (vram, dac));
    assert_eq!(colors, Some(1));
    let rec = Recording::load(&path).unwrap();
    assert_eq!(rec.card, card);
    let waits = rec
        .events
        .iter()
        .filter(|e| **e == Event::Call(Call::WaitKey))
        .count();
    assert_eq!(waits, 2);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn without_a_display_play_and_replay_say_to_use_render() {
    let dir = common::scratch("nodisplay");
    let path = dir.join("x.rec");
    record(
        &Scene::figure1(),
        CardConfig::default(),
        &path,
        Ending::File,
    );
    for args in [
        vec!["play".to_string()],
        vec!["replay".into(), path.display().to_string()],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
            .args(&args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("needs a display")
                && (err.contains("vesaray render") || err.contains("--screen-png")),
            "{err}"
        );
    }
    // Plain `vesaray` falls back to ray1.tga and says so.
    let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no display") && err.contains("ray1.tga"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(dir.join("ray1.tga")).unwrap(),
        fixture("ray1.tga")
    );
    // A damaged recording is bad input.
    std::fs::write(dir.join("bad.rec"), b"VESAREC\x1a\x01\x00").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(["replay", "bad.rec", "--screen-png", "b.png"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.join("b.png").exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// The records of a valid run in mode 101h: the mode set, `middle`, 480
/// rows with their costs, and RAY's ending (without key waits); and
/// where the rows start.
fn recording_around(middle: &[u8]) -> (Vec<u8>, usize) {
    let start = Recording {
        card: CardConfig::default(),
        events: vec![
            Event::Call(Call::SetMode {
                mode: 0x101,
                width: 640,
                height: 480,
            }),
            Event::Call(Call::LoadBlackPalette),
            Event::Call(Call::Activate),
        ],
    }
    .to_bytes();
    let mut tail = Vec::new();
    for y in 0..480u16 {
        tail.push(Event::Cost(vesaray::live::cost::Work {
            pixels: 640,
            add: 76 * 640,
            vram_bytes: 640,
            ..Default::default()
        }));
        tail.push(Event::Call(Call::Row {
            x: 0,
            y,
            bytes: (0..640).map(|x| (x + y as usize) as u8).collect(),
        }));
    }
    tail.extend([
        Event::Call(Call::Activate),
        Event::Call(Call::Beep),
        Event::Call(Call::Close),
        Event::End(255),
    ]);
    let tail = Recording {
        card: CardConfig::default(),
        events: tail,
    }
    .to_bytes();
    let mut bytes = start;
    bytes.extend_from_slice(middle);
    let tail_at = bytes.len();
    bytes.extend_from_slice(&tail[18..]);
    (bytes, tail_at)
}

/// Runs the command line; returns its exit code, stderr and peak memory
/// in KiB, as `VmHWM` of /proc shows it while the child runs (polled: a
/// peak in its last milliseconds can be missed; `getrusage` would count
/// this test process too, which the child starts as).
fn run_measured(args: &[&std::ffi::OsStr], dir: &Path) -> (Option<i32>, String, u64) {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut err = String::new();
        stderr.read_to_string(&mut err).unwrap();
        err
    });
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    let status = loop {
        if let Ok(s) = std::fs::read_to_string(&status_file) {
            let hwm = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok());
            peak = peak.max(hwm.unwrap_or(0));
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    };
    (status.code(), reader.join().unwrap(), peak)
}

#[test]
fn replay_memory_does_not_grow_with_the_recording() {
    let dir = common::scratch("memory");
    // 8 MiB of palette loads and 8 MiB of palette activations.
    let mut block = Vec::new();
    for i in 0..=255u8 {
        block.push(0x04);
        block.push(i);
        for v in [i32::from(i & 63), 7, 9] {
            block.extend_from_slice(&v.to_le_bytes());
        }
    }
    block.push(0x05);
    let mut middle = block.repeat((8 << 20) / block.len());
    middle.extend(std::iter::repeat_n(0x05u8, 8 << 20));
    let (bytes, _) = recording_around(&middle);
    let path = dir.join("long.rec");
    std::fs::write(&path, &bytes).unwrap();
    let png = dir.join("long.png");
    let (code, err, kib) = run_measured(
        &[
            "replay".as_ref(),
            path.as_os_str(),
            "--screen-png".as_ref(),
            png.as_os_str(),
        ],
        &dir,
    );
    assert_eq!(code, Some(0), "{err}");
    // The card (1 MiB of video memory, 1 MiB of PC) and the program, not
    // the 16 MiB file: a whole-file reader holds over 1 GiB.
    assert!(kib > 0, "no VmHWM seen");
    assert!(kib < 48 * 1024, "peak memory {kib} KiB");
    // What was played: the rows through the palette last loaded.
    let img = image::open(&png).unwrap().to_rgb8();
    let c = |v: u8| (v << 2) | (v >> 4);
    let p = img.get_pixel(3, 2).0;
    let i = 5u8;
    assert_eq!(p, [c(i & 63), c(7), c(9)]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn impossible_records_fail_naming_file_and_offset_and_write_nothing() {
    let dir = common::scratch("impossible");
    let (good, tail_at) = recording_around(&[]);
    let mode = |m: u16, w: u16, h: u16| {
        let mut b = good.clone();
        b[19..25].copy_from_slice(&[m.to_le_bytes(), w.to_le_bytes(), h.to_le_bytes()].concat());
        b
    };
    // The first cost record follows the start: tag, count, 14 counters.
    let mut max_cost = good.clone();
    max_cost[tail_at + 2..tail_at + 10].copy_from_slice(&u64::MAX.to_le_bytes());
    // A long file whose one bad record is near its end.
    let mut loads = Vec::new();
    for _ in 0..200_000 {
        loads.extend_from_slice(&[0x04, 9, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0]);
    }
    let (mut late, late_tail) = recording_around(&loads);
    // Beep, close, end: a second beep in place of the close.
    let ending = late.len() - 5 - 2;
    assert_eq!(late[ending], 0x07);
    late[ending + 1] = 0x07;
    let cases: Vec<(&str, Vec<u8>, usize, &str)> = vec![
        ("zero.rec", mode(0x101, 640, 0), 18, "zero size (640x0)"),
        ("zerow.rec", mode(0x101, 0, 480), 18, "zero size (0x480)"),
        (
            "tall.rec",
            mode(0x100, 640, 23831),
            18,
            "640x23831 for mode 0x100, which is 640x400",
        ),
        (
            "cost.rec",
            max_cost,
            tail_at,
            "a cost record of 18446744073709551615 pixels",
        ),
        (
            "cut.rec",
            good[..good.len() - 300].to_vec(),
            good.len() - 8 - 649,
            "the recording stops inside a row (06h) record",
        ),
        ("late.rec", late, ending + 1, "a second beep"),
    ];
    assert!(late_tail > 2_000_000);
    for (name, bytes, offset, said) in cases {
        let path = dir.join(name);
        std::fs::write(&path, &bytes).unwrap();
        let png = dir.join(format!("{name}.png"));
        for args in [
            vec![
                "replay".as_ref(),
                path.as_os_str(),
                "--screen-png".as_ref(),
                png.as_os_str(),
            ],
            vec![
                "replay".as_ref(),
                path.as_os_str(),
                "--speed".as_ref(),
                "486dx33".as_ref(),
            ],
        ] {
            let (code, err, _) = run_measured(&args, &dir);
            assert_eq!(code, Some(2), "{name} {args:?}: {err}");
            let at = format!("{}: byte {offset}: ", path.display());
            assert!(err.contains(&at) && err.contains(said), "{name}: {err}");
            assert!(!err.contains("BadValue"), "{err}");
        }
        assert!(!png.exists(), "{name}");
    }
    // Nothing else was left in the directory: no PNG, no temporary file.
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".rec"))
        .collect();
    left.sort();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(dir);
}

/// A display that counts the frames it is shown and presses no key.
#[derive(Default)]
struct Counter {
    frames: usize,
    last: Option<vesaray::vesa::screen::Frame>,
}

impl vesaray::live::play::Display for Counter {
    fn show(
        &mut self,
        frame: &vesaray::vesa::screen::Frame,
        _title: &str,
    ) -> Vec<vesaray::live::play::Input> {
        self.frames += 1;
        self.last = Some(frame.clone());
        Vec::new()
    }
}

#[test]
fn a_window_replay_streams_and_shows_a_run_of_activations_once() {
    use vesaray::live::play::{Live, PlayOptions, TotalWork};
    let dir = common::scratch("live");
    // 100,000 activations in a row, then the rows.
    let (bytes, _) = recording_around(&vec![0x05; 100_000]);
    let path = dir.join("acts.rec");
    std::fs::write(&path, &bytes).unwrap();
    let summary = RecordReader::open(&path).unwrap().summarize().unwrap();
    assert_eq!((summary.width, summary.height), (640, 480));
    assert_eq!(summary.traced_rows, 480);
    let options = PlayOptions {
        speed: vesaray::live::pace::Speed::Instant,
        hold: Some(std::time::Duration::ZERO),
        save_dir: dir.clone(),
        capture_aspect: None,
        label: "test".into(),
        total_rows: summary.traced_rows,
        total_work: TotalWork::default(),
        rough_work: TotalWork::default(),
        verbose: false,
    };
    let mut live = Live::new(RaySvga::new(summary.card), Counter::default(), options);
    let mut reader = RecordReader::open(&path).unwrap();
    let colors = replay(
        &mut reader,
        &mut live,
        |l, aside| {
            if let vesaray::live::record::Aside::Cost(w) = aside {
                l.work_slot().set(Some(*w))
            }
        },
        |l| l.quit(),
    )
    .unwrap();
    assert_eq!(colors, Some(255));
    // The pacer saw the work of every row the summary counted.
    assert_eq!(live.pacer().work(), &summary.work);
    // One frame for the run of activations, not one for each.
    assert!(live.display().frames < 2_000, "{}", live.display().frames);
    // It ends on the text screen.
    assert_eq!(live.display().last.as_ref().unwrap().height, 400);
    let _ = std::fs::remove_dir_all(dir);
}
