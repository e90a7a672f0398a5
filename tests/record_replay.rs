//! Recordings round-trip: replaying a recorded run gives the same video
//! memory and DAC, byte for byte; `vesaray replay --screen-png` shows it.

use std::path::{Path, PathBuf};
use std::process::Command;

use vesaray::cost::MeteredRows;
use vesaray::output::PendingFile;
use vesaray::raytrace::{ray_trace, Ending};
use vesaray::record::{replay, Event, RecordReader, Recorder, Recording};
use vesaray::scene::Scene;
use vesaray::trace::World;
use vesaray::vesa::{CardConfig, RaySvga};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vesaray-rec-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures/ray1")
            .join(name),
    )
    .unwrap()
}

/// Records Figure 1 (metered, as `play` does) into `path`; returns the
/// recorded run's screen at `VESA_Close`.
fn record(scene: &Scene, card: CardConfig, path: &Path, ending: Ending) -> (Vec<u8>, Vec<u8>) {
    let world: World<f32> = scene.world();
    let slot = vesaray::cost::WorkSlot::default();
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
    let dir = scratch("fig1");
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
    let dir = scratch("bw");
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
    let waits = rec.events.iter().filter(|e| **e == Event::WaitKey).count();
    assert_eq!(waits, 2);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn without_a_display_play_and_replay_say_to_use_render() {
    let dir = scratch("nodisplay");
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
            err.contains("needs a display") && err.contains("vesaray render"),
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
