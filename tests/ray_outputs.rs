//! RAY's outputs (TGA, VRAM, DAC) stay byte-identical to the reference
//! files for every window granularity and every memory size that holds
//! the mode, and the mode is refused, with RAY's message, where it does
//! not fit.

use std::path::Path;
use std::process::Command;

use vesaray::paths::engine::Engine;
use vesaray::ray::raytrace::{Ending, RayTraceError};
use vesaray::ray::{RayScreen, RaySvga};
use vesaray::scene::Scene;
use vesaray::tga;
use vesaray::vesa::CardConfig;

fn fixture(name: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/ray1")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs Figure 1 on a card; the TGA bytes and the RAYSVGA left behind.
fn run(kib: u32, gran: u32) -> Result<(Vec<u8>, RaySvga), RayTraceError> {
    let scene = Scene::figure1();
    let (w, h) = scene.render.resolution();
    let mut svga = RaySvga::new(CardConfig::new(kib, gran).unwrap());
    let mut writer = tga::Writer::new(Vec::new(), tga::Kind::TrueColor, w, h).unwrap();
    Engine::PLAIN.trace(&scene, &mut svga, &mut writer, false, Ending::File)?;
    Ok((writer.finish().unwrap(), svga))
}

#[test]
fn figure1_is_byte_identical_on_every_card_that_holds_0x101() {
    let (tga_ref, vram_ref, dac_ref) = (
        fixture("ray1.tga"),
        fixture("ray1.vram"),
        fixture("ray1.dac"),
    );
    let mut runs = 0;
    for gran in [4u32, 16, 32, 64] {
        // 0x101 needs 307,200 bytes: 320 KiB is the smallest card.
        for kib in (320..=4096).step_by(64) {
            let (tga_bytes, svga) = run(kib, gran).unwrap();
            let capture = svga.capture().expect("RAY closed the screen");
            assert!(tga_bytes == tga_ref, "TGA differs at {kib} KiB, {gran} KiB");
            assert!(
                capture.vram == vram_ref,
                "VRAM differs at {kib} KiB, {gran} KiB"
            );
            let dac: Vec<u8> = capture.dac.iter().flatten().copied().collect();
            assert!(dac == dac_ref, "DAC differs at {kib} KiB, {gran} KiB");
            // The window moved as often as the granularity demands: once
            // per bank of G bytes while tracing, and again for the read-back.
            let banks = 307_200u64.div_ceil(u64::from(gran) * 1024);
            assert!(svga.bank_switches() >= banks, "{}", svga.bank_switches());
            runs += 1;
        }
    }
    assert_eq!(runs, 4 * 60);
}

#[test]
fn grey_figure1_is_byte_identical_at_every_granularity() {
    let (tga_ref, vram_ref, dac_ref) = (
        fixture("ray1-bw.tga"),
        fixture("ray1-bw.vram"),
        fixture("ray1-bw.dac"),
    );
    let mut scene = Scene::figure1();
    scene.render.bw = true;
    let (w, h) = scene.render.resolution();
    for gran in [4u32, 16, 32, 64] {
        for kib in [320u32, 512, 2048, 4096] {
            let mut svga = RaySvga::new(CardConfig::new(kib, gran).unwrap());
            let mut writer = tga::Writer::new(Vec::new(), tga::Kind::Gray, w, h).unwrap();
            Engine::PLAIN
                .trace(&scene, &mut svga, &mut writer, false, Ending::File)
                .unwrap();
            let capture = svga.capture().unwrap();
            assert!(writer.finish().unwrap() == tga_ref, "{kib} KiB, {gran} KiB");
            assert!(capture.vram == vram_ref, "{kib} KiB, {gran} KiB");
            let dac: Vec<u8> = capture.dac.iter().flatten().copied().collect();
            assert!(dac == dac_ref, "{kib} KiB, {gran} KiB");
        }
    }
}

#[test]
fn figure1_is_refused_on_a_256_kib_card() {
    for gran in [4u32, 16, 32, 64] {
        let err = run(256, gran)
            .map(|_| ())
            .expect_err("0x101 does not fit in 256 KiB");
        let text = err.to_string();
        assert!(
            text.starts_with("Cannot set VESA mode 0x101 (640x480): "),
            "{text}"
        );
        assert!(text.contains("256 KiB"), "{text}");
    }
}

#[test]
fn set_mode_error_names_the_memory() {
    let mut svga = RaySvga::new(CardConfig::new(1024, 64).unwrap());
    let e = svga.set_mode(0x107, 1280, 1024).unwrap_err();
    assert_eq!(
        e.to_string(),
        "Cannot set VESA mode 0x107 (1280x1024): the card's 1024 KiB of video memory cannot hold it (1310720 bytes, 1280 KiB needed)"
    );
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-bios-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn render_0x107_on_1_mib_fails_with_status_2_and_writes_nothing() {
    let dir = scratch("render107");
    let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .current_dir(&dir)
        .args([
            "render",
            "--mode",
            "0x107",
            "--vram-kib",
            "1024",
            "--tga",
            "a.tga",
            "--vram",
            "a.vram",
            "--dac",
            "a.dac",
            "--png",
            "a.png",
            "--screen-png",
            "s.png",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("Cannot set VESA mode 0x107 (1280x1024): the card's 1024 KiB of video memory cannot hold it"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(out.stdout.is_empty());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(dir).unwrap();
}

/// A render reads the displayed page back at `VESA_Close` only for the
/// files made from it: with `--tga` alone its capture holds the DAC and
/// no video memory; with `--vram` the page, which is the file's bytes.
/// The TGA file and the DAC are the original's either way.
#[test]
fn the_page_is_read_back_only_for_the_files_made_from_it() {
    use vesaray::run::render::{render, Outputs};
    let dir = tempfile::tempdir().unwrap();
    let (tga, vram) = (dir.path().join("a.tga"), dir.path().join("a.vram"));
    let dac = |c: &vesaray::ray::Capture| c.dac.iter().flatten().copied().collect::<Vec<u8>>();
    let outputs = Outputs {
        tga: Some(tga.clone()),
        ..Outputs::default()
    };
    let alone = render(&Scene::figure1(), CardConfig::default(), &outputs).unwrap();
    assert!(alone.capture.vram.is_empty());
    assert!(dac(&alone.capture) == fixture("ray1.dac"));
    assert!(std::fs::read(&tga).unwrap() == fixture("ray1.tga"));
    let outputs = Outputs {
        vram: Some(vram.clone()),
        ..outputs
    };
    let with_vram = render(&Scene::figure1(), CardConfig::default(), &outputs).unwrap();
    assert!(with_vram.capture.vram == fixture("ray1.vram"));
    assert!(std::fs::read(&vram).unwrap() == fixture("ray1.vram"));
    assert!(dac(&with_vram.capture) == fixture("ray1.dac"));
    assert!(std::fs::read(&tga).unwrap() == fixture("ray1.tga"));
}
