//! `vesaray testcard` and `vesaray modes` as a user runs them.

use std::path::PathBuf;
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("vesaray-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn vesaray(dir: &PathBuf, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

/// The 16 EGA colours at 8 bits, as a VGA shows the default 16-colour
/// palette (6-bit 00h, 15h, 2Ah, 3Fh shown as 00, 55, AA, FF).
const EGA_RGB: [u32; 16] = [
    0x000000, 0x0000AA, 0x00AA00, 0x00AAAA, 0xAA0000, 0xAA00AA, 0xAA5500, 0xAAAAAA, 0x555555,
    0x5555FF, 0x55FF55, 0x55FFFF, 0xFF5555, 0xFF55FF, 0xFFFF55, 0xFFFFFF,
];

/// The default VGA 256-colour palette (6-bit), written down from the VGA
/// BIOS tables: the 16 colours, a 16-step grey ramp, nine rings of 24
/// hues (levels from "low" to 3Fh/1Ch/10h), eight blacks.
fn vga_palette() -> Vec<[u8; 3]> {
    const EGA6: [[u8; 3]; 16] = [
        [0x00, 0x00, 0x00],
        [0x00, 0x00, 0x2A],
        [0x00, 0x2A, 0x00],
        [0x00, 0x2A, 0x2A],
        [0x2A, 0x00, 0x00],
        [0x2A, 0x00, 0x2A],
        [0x2A, 0x15, 0x00],
        [0x2A, 0x2A, 0x2A],
        [0x15, 0x15, 0x15],
        [0x15, 0x15, 0x3F],
        [0x15, 0x3F, 0x15],
        [0x15, 0x3F, 0x3F],
        [0x3F, 0x15, 0x15],
        [0x3F, 0x15, 0x3F],
        [0x3F, 0x3F, 0x15],
        [0x3F, 0x3F, 0x3F],
    ];
    const GREYS: [u8; 16] = [
        0x00, 0x05, 0x08, 0x0B, 0x0E, 0x11, 0x14, 0x18, 0x1C, 0x20, 0x24, 0x28, 0x2D, 0x32, 0x38,
        0x3F,
    ];
    const LEVELS: [[u8; 5]; 9] = [
        [0x00, 0x10, 0x1F, 0x2F, 0x3F],
        [0x1F, 0x27, 0x2F, 0x37, 0x3F],
        [0x2D, 0x31, 0x36, 0x3A, 0x3F],
        [0x00, 0x07, 0x0E, 0x15, 0x1C],
        [0x0E, 0x11, 0x15, 0x18, 0x1C],
        [0x14, 0x16, 0x18, 0x1A, 0x1C],
        [0x00, 0x04, 0x08, 0x0C, 0x10],
        [0x08, 0x0A, 0x0C, 0x0E, 0x10],
        [0x0B, 0x0C, 0x0D, 0x0F, 0x10],
    ];
    // Level numbers (R, G, B) of the 24 hues: blue, magenta, red,
    // yellow, green, cyan, back to blue.
    const HUES: [[usize; 3]; 24] = [
        [0, 0, 4],
        [1, 0, 4],
        [2, 0, 4],
        [3, 0, 4],
        [4, 0, 4],
        [4, 0, 3],
        [4, 0, 2],
        [4, 0, 1],
        [4, 0, 0],
        [4, 1, 0],
        [4, 2, 0],
        [4, 3, 0],
        [4, 4, 0],
        [3, 4, 0],
        [2, 4, 0],
        [1, 4, 0],
        [0, 4, 0],
        [0, 4, 1],
        [0, 4, 2],
        [0, 4, 3],
        [0, 4, 4],
        [0, 3, 4],
        [0, 2, 4],
        [0, 1, 4],
    ];
    let mut p: Vec<[u8; 3]> = EGA6.to_vec();
    p.extend(GREYS.iter().map(|&g| [g, g, g]));
    for lv in LEVELS {
        for h in HUES {
            p.push([lv[h[0]], lv[h[1]], lv[h[2]]]);
        }
    }
    p.resize(256, [0, 0, 0]);
    p
}

fn rgb8([r, g, b]: [u8; 3]) -> u32 {
    let e = |c: u8| u32::from((c << 2) | (c >> 4));
    e(r) << 16 | e(g) << 8 | e(b)
}

fn pixel(img: &image::RgbImage, x: u32, y: u32) -> u32 {
    let p = img.get_pixel(x, y).0;
    u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2])
}

/// Draws the test card in `mode` and checks every bar, the frame and the
/// grid in the PNG.
fn check_testcard(mode: &str, w: u32, h: u32, colors: &[u32], extra: &[&str]) {
    let dir = scratch(&format!("testcard-{mode}-{}", extra.join("")));
    let mut args = vec!["testcard", "--mode", mode, "--screen-png", "t.png"];
    args.extend_from_slice(extra);
    let out = vesaray(&dir, &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(dir.join("t.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (w, h));
    let rows = if colors.len() == 16 { 1 } else { 16 };
    for (i, &want) in colors.iter().enumerate() {
        let (c, r) = ((i % 16) as u32, (i / 16) as u32);
        // Centre of the bar (a 1/16 column, 1/rows high).
        let x = (c * w / 16 + (c + 1) * w / 16) / 2;
        let y = (r * h / rows + (r + 1) * h / rows) / 2 + h / 64;
        assert_eq!(
            pixel(&img, x, y),
            want,
            "{mode}: bar {i} at ({x}, {y}) is {:06X}, not {want:06X}",
            pixel(&img, x, y)
        );
    }
    // The frame (colour 15, white) and the grid (colour 7, grey).
    for (x, y) in [(0, 0), (w - 1, h - 1), (w / 2, 0), (0, h / 2), (w - 1, 5)] {
        assert_eq!(pixel(&img, x, y), 0xFFFFFF, "{mode}: frame at ({x}, {y})");
    }
    let grey = colors[7];
    assert_eq!(pixel(&img, w / 16, h / 3), grey, "{mode}: grid");
    assert_eq!(pixel(&img, w / 3 + 3, h.div_ceil(16)), grey, "{mode}: grid");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Every pixel of the frame (the screen's edge) differs on the screen
/// from its neighbours inside, so that each edge shows.
fn assert_frame_stands_out(mode: &str, img: &image::RgbImage) {
    let (w, h) = img.dimensions();
    let mut edge: Vec<(u32, u32)> = (0..w).flat_map(|x| [(x, 0), (x, h - 1)]).collect();
    edge.extend((0..h).flat_map(|y| [(0, y), (w - 1, y)]));
    for (x, y) in edge {
        let inside = |v: u32, size: u32| v.clamp(1, size - 2);
        let (nx, ny) = (inside(x, w), inside(y, h));
        for (ix, iy) in [(nx, y), (x, ny)] {
            if (ix, iy) == (x, y) || ix == 0 || iy == 0 || ix == w - 1 || iy == h - 1 {
                continue;
            }
            assert_ne!(
                pixel(img, x, y),
                pixel(img, ix, iy),
                "{mode}: the frame at ({x}, {y}) has the colour of ({ix}, {iy}) inside it"
            );
        }
    }
}

#[test]
fn testcard_frame_differs_from_its_neighbours_in_every_mode() {
    for mode in 0x100..=0x107 {
        let mode = format!("{mode:#x}");
        let dir = scratch(&format!("testcard-frame-{mode}"));
        let out = vesaray(
            &dir,
            &["testcard", "--mode", &mode, "--screen-png", "t.png"],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let img = image::open(dir.join("t.png")).unwrap().to_rgb8();
        assert_frame_stands_out(&mode, &img);
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn testcard_0x102_shows_the_16_ega_colours() {
    check_testcard("0x102", 800, 600, &EGA_RGB, &[]);
}

#[test]
fn testcard_planar_modes_at_every_granularity() {
    for gran in ["4", "16", "32", "64"] {
        check_testcard("0x102", 800, 600, &EGA_RGB, &["--granularity", gran]);
        check_testcard("0x104", 1024, 768, &EGA_RGB, &["--granularity", gran]);
        check_testcard("0x106", 1280, 1024, &EGA_RGB, &["--granularity", gran]);
    }
}

#[test]
fn testcard_256_colour_modes_show_the_default_vga_palette() {
    let colors: Vec<u32> = vga_palette().into_iter().map(rgb8).collect();
    assert_eq!(&colors[..16], &EGA_RGB);
    for (mode, w, h) in [
        ("0x100", 640, 400),
        ("0x101", 640, 480),
        ("0x103", 800, 600),
        ("0x105", 1024, 768),
        ("0x107", 1280, 1024),
    ] {
        check_testcard(mode, w, h, &colors, &[]);
    }
    check_testcard("0x101", 640, 480, &colors, &["--granularity", "4"]);
    check_testcard("256", 640, 400, &colors, &["--vram-kib", "256"]);
}

#[test]
fn testcard_bad_input_exits_2_and_writes_nothing() {
    let dir = scratch("testcard-bad");
    for args in [
        &[
            "testcard",
            "--mode",
            "0x107",
            "--vram-kib",
            "1024",
            "--screen-png",
            "t.png",
        ][..],
        &["testcard", "--mode", "0x108", "--screen-png", "t.png"],
        &[
            "testcard",
            "--mode",
            "0x101",
            "--granularity",
            "8",
            "--screen-png",
            "t.png",
        ],
        &[
            "testcard",
            "--mode",
            "0x101",
            "--vram-kib",
            "100",
            "--screen-png",
            "t.png",
        ],
    ] {
        let out = vesaray(&dir, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "{args:?}");
    }
    let out = vesaray(
        &dir,
        &[
            "testcard",
            "--mode",
            "0x107",
            "--vram-kib",
            "1024",
            "--screen-png",
            "t.png",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.trim_end(),
        "vesaray: Cannot set VESA mode 0x107 (1280x1024): the card's 1024 KiB of video memory cannot hold it (1310720 bytes, 1280 KiB needed)"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

const KEYS: [&str; 19] = [
    "mode",
    "ModeAttributes",
    "WinAAttributes",
    "WinBAttributes",
    "WinGranularity",
    "WinSize",
    "WinASegment",
    "WinBSegment",
    "BytesPerScanLine",
    "XResolution",
    "YResolution",
    "XCharSize",
    "YCharSize",
    "NumberOfPlanes",
    "BitsPerPixel",
    "NumberOfBanks",
    "MemoryModel",
    "BankSize",
    "NumberOfImagePages",
];

#[test]
fn modes_json_has_exactly_the_keys_and_values() {
    let dir = scratch("modes");
    let out = vesaray(
        &dir,
        &[
            "modes",
            "--vram-kib",
            "1024",
            "--granularity",
            "16",
            "--json",
        ],
    );
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let top: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(top, ["VbeInfoBlock", "modes"]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 8);
    let mut keys: Vec<&str> = KEYS.to_vec();
    keys.sort_unstable();
    for (i, m) in modes.iter().enumerate() {
        let obj = m.as_object().unwrap();
        let mut got: Vec<&str> = obj.keys().map(String::as_str).collect();
        got.sort_unstable();
        assert_eq!(got, keys);
        assert!(obj.values().all(|v| v.is_u64()));
        assert_eq!(obj["mode"], 0x100 + i as u64);
        assert_eq!(obj["WinGranularity"], 16);
        assert_eq!(obj["WinSize"], 64);
        assert_eq!(obj["WinASegment"], 0xA000);
    }
    // 1 MiB: pages 3 2 3 1 1 0 0 0; 0x107 unsupported (1Ah).
    let pages: Vec<u64> = modes
        .iter()
        .map(|m| m["NumberOfImagePages"].as_u64().unwrap())
        .collect();
    assert_eq!(pages, vec![3, 2, 3, 1, 1, 0, 0, 0]);
    let attrs: Vec<u64> = modes
        .iter()
        .map(|m| m["ModeAttributes"].as_u64().unwrap())
        .collect();
    assert_eq!(attrs, vec![0x1B, 0x1B, 0x1B, 0x1B, 0x1B, 0x1B, 0x1B, 0x1A]);
    assert_eq!(modes[2]["BytesPerScanLine"], 100);
    assert_eq!(modes[2]["NumberOfPlanes"], 4);
    assert_eq!(modes[2]["MemoryModel"], 3);
    // The table form says the same.
    let out = vesaray(&dir, &["modes", "--vram-kib", "1024"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("1024 KiB of video memory (16 blocks of 64 KiB)"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 10);
    assert!(text.lines().last().unwrap().contains("no (memory)"));
    // The JSON's VbeInfoBlock says what the header line says.
    let info = &v["VbeInfoBlock"];
    assert_eq!(info["VESASignature"], "VESA");
    assert_eq!(info["VESAVersion"], 0x0102);
    assert_eq!(info["TotalMemory"], 16);
    let header = text.lines().next().unwrap();
    let oem = info["OEMString"].as_str().unwrap();
    assert!(!oem.is_empty());
    assert!(
        header.starts_with(&format!("VESA 1.2 BIOS \"{oem}\": ")),
        "{header}"
    );
    let caps = info["Capabilities"].as_u64().unwrap();
    assert!(
        header.ends_with(&format!("capabilities {caps:#x}")),
        "{header}"
    );
    for ptr in ["OEMStringPtr", "VideoModePtr"] {
        let keys: Vec<&str> = info[ptr]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        assert_eq!(keys, ["offset", "segment"], "{ptr}");
    }
    // Bad configuration: status 2.
    let out = vesaray(&dir, &["modes", "--granularity", "3"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(dir).unwrap();
}

/// `testcard --vram --dac`: video memory holds the card's indices (packed:
/// one byte per pixel; planar: four planes of bits), the DAC its default
/// palette, and `--screen-png` beside them shows the same picture.
#[test]
fn testcard_writes_video_memory_and_the_dac() {
    use vesaray::study::testcard::index_at;
    for (mode, w, h, colors) in [
        ("0x101", 640usize, 480usize, 256usize),
        ("0x100", 640, 400, 256),
        ("0x102", 800, 600, 16),
        ("0x104", 1024, 768, 16),
    ] {
        let dir = scratch(&format!("testcard-vram-{mode}"));
        let out = vesaray(
            &dir,
            &[
                "testcard",
                "--mode",
                mode,
                "--vram",
                "t.vram",
                "--dac",
                "t.dac",
                "--screen-png",
                "t.png",
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let vram = std::fs::read(dir.join("t.vram")).unwrap();
        let dac = std::fs::read(dir.join("t.dac")).unwrap();
        assert_eq!(dac.len(), 768);
        let png = image::open(dir.join("t.png")).unwrap().to_rgb8();
        let expand = |c: u8| (c << 2) | (c >> 4);
        let index = |x: usize, y: usize| -> usize {
            if colors == 256 {
                vram[y * w + x] as usize
            } else {
                let page = w / 8 * h;
                (0..4)
                    .map(|p| ((vram[p * page + y * (w / 8) + x / 8] >> (7 - x % 8)) & 1) << p)
                    .sum::<u8>() as usize
            }
        };
        if colors == 256 {
            assert_eq!(vram.len(), w * h, "{mode}");
        } else {
            assert_eq!(vram.len(), 4 * w / 8 * h, "{mode}");
        }
        for y in (0..h).step_by(3) {
            for x in (0..w).step_by(5).chain([w - 1]) {
                let i = index(x, y);
                assert_eq!(
                    i,
                    index_at(w, h, colors, x, y) as usize,
                    "{mode} ({x}, {y})"
                );
                if colors == 256 {
                    // The screen shows the byte through the DAC written.
                    let rgb = [0, 1, 2].map(|c| expand(dac[3 * i + c]));
                    assert_eq!(
                        png.get_pixel(x as u32, y as u32).0,
                        rgb,
                        "{mode} ({x}, {y})"
                    );
                }
            }
        }
        if colors == 256 {
            assert_eq!(
                &dac[..3 * 16],
                EGA_RGB
                    .iter()
                    .flat_map(|c| { [(c >> 16) as u8 >> 2, (c >> 8) as u8 >> 2, *c as u8 >> 2] })
                    .collect::<Vec<u8>>()
            );
        }
        std::fs::remove_dir_all(dir).unwrap();
    }
}
