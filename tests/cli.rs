//! The `vesaray` command line: the default run, `render`, and how bad
//! input is reported (one clear message, exit status 2, or 1 for I/O
//! failures; no panic; no output file created or overwritten).

#[allow(dead_code)]
mod common;

use std::fs;

use common::{bin, fixture, names, scratch, stderr};

#[test]
fn plain_vesaray_writes_ray1_tga_and_says_so() {
    let dir = scratch("default");
    let o = bin()
        .current_dir(&dir)
        .env_remove("DISPLAY")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout), "Colors used : 255\n");
    assert!(stderr(&o).contains("ray1.tga"), "{}", stderr(&o));
    assert_eq!(
        fs::read(dir.join("ray1.tga")).unwrap(),
        fs::read(fixture("ray1/ray1.tga")).unwrap()
    );
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn render_writes_the_reference_files() {
    let dir = scratch("render");
    let o = bin()
        .current_dir(&dir)
        .args([
            "render", "--tga", "a.tga", "--vram", "a.vram", "--dac", "a.dac",
        ])
        .args(["--png", "a.png", "--screen-png", "s.png"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout), "Colors used : 255\n");
    for ext in ["tga", "vram", "dac"] {
        assert_eq!(
            fs::read(dir.join(format!("a.{ext}"))).unwrap(),
            fs::read(fixture(&format!("ray1/ray1.{ext}"))).unwrap(),
            "{ext}"
        );
    }
    // --png is the true-colour picture, --screen-png VRAM through the DAC.
    let png = image::open(dir.join("a.png")).unwrap().to_rgb8();
    let tga = fs::read(fixture("ray1/ray1.tga")).unwrap();
    for (i, px) in png.pixels().enumerate() {
        let bgr = &tga[18 + 3 * i..18 + 3 * i + 3];
        assert_eq!(px.0, [bgr[2], bgr[1], bgr[0]]);
    }
    let screen = image::open(dir.join("s.png")).unwrap().to_rgb8();
    let vram = fs::read(fixture("ray1/ray1.vram")).unwrap();
    let dac = fs::read(fixture("ray1/ray1.dac")).unwrap();
    let show = |c: u8| (c << 2) | (c >> 4);
    for (px, &i) in screen.pixels().zip(&vram) {
        let e = &dac[3 * i as usize..3 * i as usize + 3];
        assert_eq!(px.0, [show(e[0]), show(e[1]), show(e[2])]);
    }
    // A newcomer's scratch directory holds only the files asked for.
    assert_eq!(names(&dir), ["a.dac", "a.png", "a.tga", "a.vram", "s.png"]);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn render_grey_with_reference_scene() {
    let dir = scratch("grey");
    let o = bin()
        .current_dir(&dir)
        .arg("render")
        .arg(fixture("ray1/ray1.toml"))
        .args(["--bw", "--tga", "b.tga", "--vram", "b.vram"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout), "Colors used : 1\n");
    assert_eq!(
        fs::read(dir.join("b.tga")).unwrap(),
        fs::read(fixture("ray1/ray1-bw.tga")).unwrap()
    );
    assert_eq!(
        fs::read(dir.join("b.vram")).unwrap(),
        fs::read(fixture("ray1/ray1-bw.vram")).unwrap()
    );
    fs::remove_dir_all(dir).unwrap();
}

/// Runs `render` on a scene text; checks the exit status, that stderr
/// holds each of `needles`, that nothing panicked, and that neither the
/// existing good output file nor a new one was touched.
fn bad_scene(name: &str, text: &str, code: i32, needles: &[&str]) {
    let dir = scratch(name);
    let scene = dir.join(format!("{name}.toml"));
    fs::write(&scene, text).unwrap();
    fs::write(dir.join("good.tga"), b"a good file").unwrap();
    let o = bin()
        .current_dir(&dir)
        .arg("render")
        .arg(&scene)
        .args(["--tga", "good.tga", "--vram", "new.vram"])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{name}: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{name}: one message: {err}");
    for n in needles {
        assert!(err.contains(n), "{name}: `{n}` not in: {err}");
    }
    assert!(o.stdout.is_empty(), "{name}: printed {:?}", o.stdout);
    assert_eq!(fs::read(dir.join("good.tga")).unwrap(), b"a good file");
    let left = names(&dir);
    assert_eq!(left.len(), 2, "{name}: files left: {left:?}");
    fs::remove_dir_all(dir).unwrap();
}

const HEAD: &str = "camera = [320, -150, 240]\nambient = [40, 40, 40]\n";

#[test]
fn malformed_toml() {
    bad_scene(
        "malformed",
        "camera = [320, -150, 240\nambient = [1,2,3]\n",
        2,
        &["malformed.toml:"],
    );
}

#[test]
fn wrong_type() {
    let text = format!("{HEAD}[[light]]\nposition = [1, 2, 3]\ncolor = \"white\"\n");
    bad_scene(
        "wrongtype",
        &text,
        2,
        &["wrongtype.toml:5:9:", "invalid type"],
    );
}

#[test]
fn unknown_key() {
    let text = format!("{HEAD}[render]\nmode = 0x101\nzoom = 2\n");
    bad_scene(
        "unknown",
        &text,
        2,
        &["unknown.toml:5:1:", "unknown field `zoom`"],
    );
}

#[test]
fn mode_outside_range() {
    let text = format!("{HEAD}[render]\nmode = 0x108\n");
    bad_scene("mode108", &text, 2, &["mode108.toml:4:8:", "0x108"]);
}

#[test]
fn bare_mode_digits_are_refused_with_the_mode_meant() {
    // `mode = 101` is decimal 101: the error is at its line and column and
    // suggests 0x101 with the list of modes.
    let text = format!("{HEAD}[render]\nmode = 101\n");
    bad_scene(
        "mode101",
        &text,
        2,
        &[
            "mode101.toml:4:8:",
            "did you mean 0x101 (101h)?",
            "0x107 1280x1024",
        ],
    );
    let text = format!("{HEAD}[render]\nmode = \"108h\"\n");
    bad_scene("mode108h", &text, 2, &["mode108h.toml:4:8:", "0x108"]);
}

#[test]
fn the_scene_file_writes_modes_as_the_docs_do() {
    // `"101h"` (a string), `0x101` and `257` are Figure 1's own mode.
    let dir = scratch("modes");
    let base = fs::read_to_string(fixture("ray1/ray1.toml")).unwrap();
    let start = base.find("mode = ").expect("ray1.toml names its mode");
    let end = start + base[start..].find('\n').unwrap();
    for mode in ["\"101h\"", "\"101H\"", "0x101", "257"] {
        let text = format!("{}mode = {mode}{}", &base[..start], &base[end..]);
        fs::write(dir.join("s.toml"), text).unwrap();
        let o = bin()
            .current_dir(&dir)
            .args(["render", "s.toml", "--tga", "-"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{mode}: {}", stderr(&o));
        assert_eq!(
            o.stdout,
            fs::read(fixture("ray1/ray1.tga")).unwrap(),
            "{mode}"
        );
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn sixteen_colour_mode() {
    let text = format!("{HEAD}[render]\nmode = 0x104\n");
    bad_scene("mode104", &text, 2, &["mode104.toml:4:8:", "16-colour"]);
}

#[test]
fn more_than_ten_lights() {
    let mut text = HEAD.to_string();
    for _ in 0..11 {
        text.push_str("[[light]]\nposition = [1, 2, 3]\ncolor = [1, 1, 1]\n");
    }
    bad_scene("lights", &text, 2, &["lights.toml:33:1:", "at most 10"]);
}

#[test]
fn non_finite_number() {
    let text = "camera = [320, -150, inf]\nambient = [40, 40, 40]\n";
    bad_scene("inf", text, 2, &["inf.toml:1:", "finite"]);
    let text = "camera = [320, -150, 240]\nambient = [40, nan, 40]\n";
    bad_scene("nan", text, 2, &["nan.toml:2:", "finite"]);
}

#[test]
fn object_without_its_geometry() {
    let text =
        format!("{HEAD}[[object]]\nkind = \"sphere\"\ncenter = [0, 1, 2]\ncolor = [1, 1, 1]\n");
    bad_scene("noradius", &text, 2, &["noradius.toml:3:1:", "radius"]);
    let text = format!("{HEAD}[[object]]\nkind = \"cone\"\ncolor = [1, 1, 1]\n");
    bad_scene(
        "cone",
        &text,
        2,
        &["cone.toml:4:8:", "unknown object kind `cone`"],
    );
}

#[test]
fn missing_scene_file() {
    let dir = scratch("missing");
    let o = bin()
        .current_dir(&dir)
        .args(["render", "nope.toml", "--tga", "x.tga"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("nope.toml") && err.contains("cannot read"),
        "{err}"
    );
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn unwritable_output_path() {
    let dir = scratch("unwritable");
    fs::write(dir.join("a.tga"), b"keep").unwrap();
    let o = bin()
        .current_dir(&dir)
        .args(["render", "--tga", "a.tga", "--vram", "no/such/dir/a.vram"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("no/such/dir/a.vram"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty());
    assert_eq!(fs::read(dir.join("a.tga")).unwrap(), b"keep");
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_options() {
    for args in [
        &["render", "--mode", "0x102"][..],
        &["render", "--mode", "0x99"],
        &["render", "--mode", "banana"],
        &["render", "--features", "diffuse,glossy"],
        &["render", "--spread", "-1"],
        &["render", "--vram-kib", "100"],
        &["render", "--granularity", "8"],
        &["render", "--palette-size", "31", "--visibility", "32"],
        &["render", "--tga", "same.out", "--vram", "same.out"],
    ] {
        let dir = scratch("options");
        let o = bin().current_dir(&dir).args(args).output().unwrap();
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            0,
            "{args:?} wrote files"
        );
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn mode_numbers_as_the_vesa_documents_write_them() {
    let dir = scratch("mode-notations");
    let dac = fs::read(fixture("ray1/ray1.dac")).unwrap();
    for mode in ["0x101", "101h", "101H", "257"] {
        let o = bin()
            .current_dir(&dir)
            .args(["render", "--mode", mode, "--dac", "-"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{mode}: {}", stderr(&o));
        assert_eq!(o.stdout, dac, "{mode}");
        let o = bin()
            .current_dir(&dir)
            .args(["testcard", "--mode", mode])
            .output()
            .unwrap();
        assert!(o.status.success(), "{mode}: {}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).starts_with("Test card in mode 0x101 "));
    }
    // A bare 101: refused, with the mode it probably means and the list.
    for command in ["render", "testcard", "estimate"] {
        let o = bin()
            .current_dir(&dir)
            .args([command, "--mode", "101"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{command}");
        let err = stderr(&o);
        assert!(
            err.contains("did you mean 0x101 (101h)?"),
            "{command}: {err}"
        );
        assert!(
            err.contains("0x100 640x400, 0x101 640x480"),
            "{command}: {err}"
        );
    }
    assert!(names(&dir).is_empty());
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn usage_errors_exit_2_with_the_usage_line() {
    let dir = scratch("usage");
    for args in [
        &["inspect", "1", "2", "3"][..],
        &["inspect"],
        &["palette", "--spreads", "0 x"],
        &["palette", "--sizes", "0"],
        &["bios-script"],
        &["render", "a.toml", "b.toml"],
    ] {
        let o = bin().current_dir(&dir).args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("Usage: vesaray "), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    assert!(names(&dir).is_empty());
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_list_accepts_the_format_its_help_shows() {
    let help = bin().args(["palette", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    assert!(help.contains("[default: 0,3,7,15]"), "{help}");
    for list in ["0,3,7,15", "0 3 7 15", "0, 3"] {
        assert_eq!(
            vesaray_list_check(list),
            Some(2),
            "--spreads {list:?} is read, so only --sizes 0 fails"
        );
    }
}

/// The exit status of `palette --spreads LIST --sizes 0`: 2 with a
/// message about `--sizes` once LIST was read.
fn vesaray_list_check(list: &str) -> Option<i32> {
    let o = bin()
        .args(["palette", "--spreads", list, "--sizes", "0"])
        .output()
        .unwrap();
    assert!(
        stderr(&o).contains("--sizes: A must be 1 to 255"),
        "{list}: {}",
        stderr(&o)
    );
    o.status.code()
}

#[test]
fn testcard_says_which_options_write_a_file() {
    let o = bin()
        .args(["testcard", "--mode", "0x102"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(
        stderr(&o)
            .contains("wrote no file; name one with --screen-png FILE, --vram FILE or --dac FILE"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn help_explains_the_options() {
    let o = bin().args(["render", "--help"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for opt in [
        "--tga",
        "--png",
        "--screen-png",
        "--vram",
        "--dac",
        "--mode",
        "--bw",
        "--spread",
        "--search",
        "--features",
        "--vram-kib",
        "--granularity",
    ] {
        assert!(text.contains(opt), "{opt} missing from --help");
    }
}

#[test]
fn bench_quick_measures_figure1_and_its_table_replots() {
    let dir = scratch("bench-quick");
    let o = bin()
        .current_dir(&dir)
        .args(["bench", "--quick", "--plot", "q.png"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        out.lines().filter(|l| l.starts_with("figure1 ")).count(),
        4,
        "{out}"
    );
    // The plot again from the printed table: the same picture.
    fs::write(dir.join("table.txt"), &o.stdout).unwrap();
    let again = bin()
        .current_dir(&dir)
        .args(["bench", "--from-table", "table.txt", "--plot", "again.png"])
        .output()
        .unwrap();
    assert!(again.status.success(), "{}", stderr(&again));
    let size = |f: &str| image::open(dir.join(f)).unwrap().to_rgb8().dimensions();
    assert_eq!(size("again.png"), size("q.png"));
    fs::remove_dir_all(dir).unwrap();
}
