//! `vesaray palette`: RAY's own row is the reference screen, and the
//! peers run on the same picture.

use std::process::Command;

use vesaray::scene::Scene;
use vesaray::study::quantize::metrics::Reference;
use vesaray::study::quantize::picture::{Indexed, Picture};
use vesaray::study::quantize::study::{self, Sweep};

const VRAM: &[u8] = include_bytes!("../fixtures/ray1/ray1.vram");
const DAC: &[u8] = include_bytes!("../fixtures/ray1/ray1.dac");
const TGA: &[u8] = include_bytes!("../fixtures/ray1/ray1.tga");

fn no_sweep() -> Sweep {
    Sweep {
        spreads: vec![],
        searches: vec![],
        sizes: vec![],
        visibilities: vec![],
    }
}

#[test]
fn own_row_is_the_reference_screen_and_its_error() {
    let (result, pictures) = study::run(&Scene::figure1(), &no_sweep()).unwrap();
    // The picture is the TGA file's.
    let tga_rgb: Vec<u8> = TGA[18..]
        .chunks_exact(3)
        .flat_map(|p| [p[2], p[1], p[0]])
        .collect();
    assert_eq!(pictures.picture.rgb, tga_rgb);
    // The screen is ray1.vram through ray1.dac.
    assert_eq!(pictures.own.indices, VRAM);
    let dac: Vec<u8> = pictures.own.dac.iter().flatten().copied().collect();
    assert_eq!(dac, DAC);
    let own = result.own_row();
    assert_eq!(own.colors_used, Some(255));
    // Its error is the reference screen's error.
    let mut reference_dac = [[0u8; 3]; 256];
    for (i, d) in reference_dac.iter_mut().enumerate() {
        d.copy_from_slice(&DAC[3 * i..3 * i + 3]);
    }
    let reference_screen = Indexed {
        width: 640,
        height: 480,
        indices: VRAM.to_vec(),
        dac: reference_dac,
    };
    let picture = Picture {
        width: 640,
        height: 480,
        rgb: tga_rgb,
    };
    let m = Reference::new(&picture).measure(&reference_screen);
    assert_eq!(own.metrics, m);
    assert_eq!(m.colors_on_screen, 255);
    assert_eq!(m.black_pixels, 4053);
    assert!(m.psnr > 20.0 && m.psnr < 30.0, "{}", m.psnr);
    // The offline quantisers beat it on this picture, the cube is online.
    for r in &result.rows {
        if r.method == "neuquant" || r.method == "wu" {
            assert!(r.metrics.psnr > m.psnr + 5.0, "{r:?}");
            assert!(r.metrics.mean_de2000 < m.mean_de2000, "{r:?}");
            assert!(!r.online && r.passes == 2);
        }
    }
    let methods: Vec<&str> = result.rows.iter().map(|r| r.method).collect();
    assert_eq!(methods, ["associative", "neuquant", "wu", "cube"]);
    assert!(result.to_text().contains("Colors used : 255"));
}

#[test]
fn cli_json_and_sheet() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-palette-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sheet = dir.join("sheet.png");
    let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args([
            "palette",
            "--json",
            "--spreads",
            "3,7",
            "--searches",
            "3",
            "--sizes",
            "63",
        ])
        .args(["--visibilities", "10", "--sheet"])
        .arg(&sheet)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2 + 3);
    let own: Vec<_> = rows
        .iter()
        .filter(|r| r["scene_settings"] == true)
        .collect();
    assert_eq!(own.len(), 1);
    assert_eq!(own[0]["colors_used"], 255);
    let png = image::open(&sheet).unwrap();
    assert_eq!(
        (png.width(), png.height()),
        (3 * 640 + 4 * 8, 2 * (480 + 24) + 3 * 8)
    );
    // Each tile has its caption drawn in the strip under it.
    let png = png.to_rgb8();
    for k in 0..6u32 {
        let (x0, y0) = (8 + (k % 3) * 648, 8 + (k / 3) * (480 + 24 + 8) + 480);
        let lit = (x0..x0 + 640)
            .flat_map(|x| (y0..y0 + 24).map(move |y| (x, y)))
            .filter(|&(x, y)| png.get_pixel(x, y).0.iter().all(|&v| v > 150))
            .count();
        assert!(lit > 200, "tile {k}: {lit} caption pixels");
    }
    std::fs::remove_dir_all(&dir).unwrap();
    // Grey mode has no palette to study: bad input.
    let out = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(["palette", "--bw"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
