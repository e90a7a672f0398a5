//! Writes the crops of `docs/quirks.md`: for every
//! `<!-- quirk id=ID scene=SCENE x=X y=Y image=IMAGE -->` marker, a
//! 40x30 window of the picture around the pixel, enlarged 8 times, with
//! the pixel framed, to `docs/img/quirk-ID.png`.
//!
//! IMAGE is `true` (the true-colour TGA picture) or `screen` (what the
//! 256-colour or grey screen shows: video memory through the DAC).
//!
//! Run from the crate root: `cargo run --release --example quirk_crops`.

use std::collections::BTreeMap;
use std::path::Path;

use vesaray::run::output::PendingFile;
use vesaray::run::render::write_png;
use vesaray::scene::Scene;
use vesaray::study::inspect::Run;
use vesaray::vesa::CardConfig;

const W: i64 = 40;
const H: i64 = 30;
const ZOOM: i64 = 8;

fn scene(name: &str) -> Scene {
    match name {
        "figure1" => Scene::figure1(),
        "figure1-bw" => {
            let mut s = Scene::figure1();
            s.render.bw = true;
            s
        }
        path => Scene::load(Path::new(path)).expect("scene file"),
    }
}

fn main() {
    let catalogue = std::fs::read_to_string("docs/quirks.md").expect("run from the crate root");
    let mut runs: BTreeMap<String, Run> = BTreeMap::new();
    for line in catalogue.lines() {
        let Some(rest) = line.trim().strip_prefix("<!-- quirk ") else {
            continue;
        };
        let kv: BTreeMap<&str, &str> = rest
            .trim_end_matches("-->")
            .split_whitespace()
            .filter_map(|w| w.split_once('='))
            .collect();
        let (id, name, image) = (kv["id"], kv["scene"], kv["image"]);
        let (x, y): (i64, i64) = (kv["x"].parse().unwrap(), kv["y"].parse().unwrap());
        let run = runs
            .entry(name.to_string())
            .or_insert_with(|| Run::new(&scene(name), CardConfig::default()).expect("run"));
        let (sw, sh) = (run.width as i64, run.height as i64);
        let pixel = |px: i64, py: i64| -> [u8; 3] {
            let pos = (py * sw + px) as usize;
            match image {
                "true" if !run.settings.bw => {
                    let b = &run.tga[3 * pos..3 * pos + 3];
                    [b[2], b[1], b[0]]
                }
                _ => {
                    let i = run.vram[py as usize * run.bytes_per_line + px as usize];
                    run.dac[i as usize].map(|c| (c << 2) | (c >> 4))
                }
            }
        };
        let x0 = (x - W / 2).clamp(0, sw - W);
        let y0 = (y - H / 2).clamp(0, sh - H);
        let mut rgb = Vec::with_capacity((W * H * ZOOM * ZOOM * 3) as usize);
        for oy in 0..H * ZOOM {
            for ox in 0..W * ZOOM {
                let (px, py) = (x0 + ox / ZOOM, y0 + oy / ZOOM);
                let mut c = pixel(px, py);
                // Frame the pixel: a 2-pixel ring just outside its block.
                let (fx, fy) = ((x - x0) * ZOOM, (y - y0) * ZOOM);
                let inside = |v: i64, f: i64, m: i64| v >= f - m && v < f + ZOOM + m;
                if inside(ox, fx, 3)
                    && inside(oy, fy, 3)
                    && !(inside(ox, fx, 1) && inside(oy, fy, 1))
                {
                    c = [255, 0, 255];
                }
                rgb.extend_from_slice(&c);
            }
        }
        let path = format!("docs/img/quirk-{id}.png");
        let file = PendingFile::create(Path::new(&path)).expect("create");
        write_png(file, &rgb, (W * ZOOM) as u32, (H * ZOOM) as u32).expect("png");
        println!("{path}: ({x}, {y}) of {name}, {image}");
    }
}
