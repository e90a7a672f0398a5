//! `render --png` writes the TGA's picture: decoded, the PNG and the TGA
//! hold the same pixels, in colour mode and in grey mode (`--bw`).

mod common;

use common::{fixture, names, run, scratch, stderr};

/// Renders Figure 1 (grey with `bw`) to `p.tga` and `p.png` and returns
/// both pictures decoded as R,G,B, with the PNG's colour type.
fn tga_and_png(name: &str, bw: bool) -> (image::RgbImage, image::RgbImage, image::ColorType) {
    let dir = scratch(name);
    let scene = fixture("ray1/ray1.toml");
    let mut args = vec!["render", scene.to_str().unwrap()];
    if bw {
        args.push("--bw");
    }
    args.extend(["--tga", "p.tga", "--png", "p.png"]);
    let o = run(&dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(names(&dir), ["p.png", "p.tga"]);
    let tga = image::open(dir.join("p.tga")).unwrap();
    let png = image::open(dir.join("p.png")).unwrap();
    let color = png.color();
    std::fs::remove_dir_all(&dir).unwrap();
    (tga.to_rgb8(), png.to_rgb8(), color)
}

/// The first pixel where `a` and `b` differ, if any.
fn first_difference(a: &image::RgbImage, b: &image::RgbImage) -> Option<(u32, u32)> {
    assert_eq!(a.dimensions(), b.dimensions());
    a.enumerate_pixels()
        .find(|&(x, y, p)| p != b.get_pixel(x, y))
        .map(|(x, y, _)| (x, y))
}

#[test]
fn colour_png_is_the_colour_tga() {
    let (tga, png, color) = tga_and_png("colour", false);
    assert_eq!(color, image::ColorType::Rgb8);
    assert_eq!(first_difference(&tga, &png), None);
}

#[test]
fn grey_png_is_the_grey_tga() {
    let (tga, png, color) = tga_and_png("grey", true);
    assert_eq!(color, image::ColorType::L8, "a grey run's PNG is grey");
    assert_eq!(first_difference(&tga, &png), None);
    // The picture is not all one grey.
    assert!(tga.pixels().any(|p| p != tga.get_pixel(0, 0)));
}
