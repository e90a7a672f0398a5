use super::*;
use direct::read_direct;

const FIGURE1: &str = include_str!("../../fixtures/ray1/ray1.toml");
const MANY_1024: &str = include_str!("../../scenes/many-1024.toml");

/// The whole file read as one, as `Scene::parse` does when the pieces
/// fail.
fn whole(src: &str) -> Result<Scene, SceneError> {
    Scene::parse_whole(src, "t.toml")
}

/// A long scene: the head, then `n` spheres, each `[[object]]` line
/// as `header` writes it.
fn long_scene(head: &str, n: usize, header: &str) -> String {
    let mut src = format!("camera = [0, -100, 0]\nambient = [1, 2, 3]\n{head}");
    for k in 0..n {
        src += &format!(
            "{header}\nkind = \"sphere\"\ncenter = [{k}, 500, 0]\nradius = 2\ncolor = [1, 2, 3]\n\n"
        );
    }
    src
}

/// `Scene::parse` of `src` is what the whole file read as one gives
/// (the same scene, or the same error), and the file is read directly
/// or not as `plain` says. The parse's result.
fn parses_as_whole(src: &str, plain: bool) -> Result<Scene, SceneError> {
    assert_eq!(read_plain(src).is_some(), plain, "{src:.300}");
    let parsed = Scene::parse(src, "t.toml");
    match (&parsed, whole(src)) {
        (Ok(p), Ok(w)) => assert_eq!(*p, w),
        (Err(p), Err(w)) => assert_eq!(p.to_string(), w.to_string()),
        (p, w) => panic!("parse {p:?}, whole file {w:?}"),
    }
    parsed
}

/// The checks of the scene read directly give what they give on `toml`'s
/// reading, errors and their positions included: the spans are the
/// whole file's.
fn checks_as_whole(src: &str) -> Result<Scene, SceneError> {
    let direct = read_plain(src).expect("a plain file");
    let checked = Scene::check(&direct, src, "t.toml");
    assert_eq!(checked, whole(src));
    checked
}

#[test]
fn a_long_file_read_in_pieces_is_the_whole_file() {
    assert!(second_half_header(MANY_1024).is_some());
    let scene = checks_as_whole(MANY_1024).unwrap();
    assert_eq!(scene.objects.len(), 1025);
    let crlf = long_scene(
        "[[light]]\nposition = [0, 0, 0]\ncolor = [9, 9, 9]\n",
        2000,
        "[[object]]\r",
    );
    parses_as_whole(&crlf, true).unwrap();
    checks_as_whole(&crlf).unwrap();
}

#[test]
fn a_file_read_in_chunks_is_the_whole_file() {
    // One piece of several chunks, LF and CRLF, and a long file whose
    // pieces have several chunks each.
    for (n, header) in [
        (400, "[[object]]"),
        (400, "[[object]]\r"),
        (3000, "[[object]]"),
    ] {
        let src = long_scene("", n, header);
        assert!(src.len() > 3 * direct::CHUNK);
        assert_eq!(parses_as_whole(&src, true).unwrap().objects.len(), n);
        checks_as_whole(&src).unwrap();
        // An error in the last chunk keeps the whole file's position.
        let bad = src.replace("center = [399, 500, 0]", "center = [399, 500, \"x\"]");
        let error = parses_as_whole(&bad, false).map(|_| ()).unwrap_err();
        let (line, column) = pieces::line_column(&bad, bad.find("\"x\"").unwrap());
        let at = format!("t.toml:{line}:{column}:");
        assert!(error.to_string().starts_with(&at), "{error}");
        let late = format!("{src}[[object]]\nkind = \"cube\"\ncolor = [1, 2, 3]\n");
        let direct = read_plain(&late).expect("a plain file");
        assert_eq!(Scene::check(&direct, &late, "t.toml"), whole(&late));
    }
}

#[test]
fn a_string_across_the_end_of_a_chunk_is_not_cut() {
    // A multi-line string of header lines over the end of the first
    // chunk: the chunk that ends in it does not lex cleanly, and the
    // file is read by `toml`, with its own error.
    let lines = "[[object]]\n".repeat(2 * direct::CHUNK / 11);
    let src = long_scene(
        &format!("[render]\nfeatures = [\"\"\"\n{lines}\"\"\"]\n"),
        100,
        "[[object]]",
    );
    let cut = pieces::header_line_from(&src, direct::CHUNK).unwrap();
    assert!(cut < src.find("\"\"\"]").unwrap());
    let error = parses_as_whole(&src, false).unwrap_err().to_string();
    assert!(error.contains("feature"), "{error}");
    // The same string closed before the end of the chunk is read directly.
    let short = long_scene(
        "[render]\nfeatures = [\"\"\"\n[[object]]\n\"\"\"]\n",
        300,
        "[[object]]",
    );
    assert!(parses_as_whole(&short, true).is_err());
}

#[test]
fn a_long_file_is_cut_at_a_character_boundary() {
    // A comment of two-byte characters across the middle of the file.
    let objects = long_scene("", 1000, "[[object]]");
    let src = format!("# {}\n{objects}", "é".repeat(objects.len()));
    assert!(!src.is_char_boundary(src.len() / 2));
    let at = second_half_header(&src).unwrap();
    assert!(at > src.len() / 2 && src[at..].starts_with("[[object]]"));
    assert_eq!(parses_as_whole(&src, true).unwrap().objects.len(), 1000);
}

#[test]
fn plain_files_read_directly_are_what_toml_reads() {
    let head = "camera = [0, -100, 0]\nambient = [1, 2, 3]\n";
    let sphere =
        "[[object]]\nkind = \"sphere\"\ncenter = [1, 500, 0]\nradius = 2\ncolor = [1, 2, 3]\n";
    let mut plain = vec![FIGURE1.to_string()];
    for dir in ["fixtures/scenes", "scenes"] {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                plain.push(std::fs::read_to_string(path).unwrap());
            }
        }
    }
    // The ways TOML has of writing the same keys and numbers.
    for variant in [
        "\"camera\" = [0.5, -1e2, +3]\n'ambient' = [1_0, 0x1F, 0o17]\n",
        "camera = [ 0 , 0 , 0 , ] # trailing comma\nambient = [\n  1,\n  2,\n  3\n]\n",
        "camera = [0, 0, 0]\r\nambient = [0, 0, 0]\r\n[ render ]\r\nmode = 0x103\r\nfeatures = []\r\n",
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[render]\nfeatures = ['diffuse', \"shadow\", \"\"\"specular\"\"\"]\nbw = true\nspread = 0b11\nsearch = 0\npalette_size = 255\nvisibility = 255\n",
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[[ object ]]\nkind = 'plane'\nnormal = [0, 0, 1]\nd = -1.5E3\ncolor = [1, 1, 1]\nrd = 0\nrs = 1.0\nrr = 0.25\nmax_ref = -3\nmake_shadow = false\n",
        "# a comment\n\n\tcamera=[0,0,0]\nambient=[0,0,0]\n[[object]]\nkind=\"sph\\u0065re\"\ncenter=[0,9,0]\nradius=1\ncolor=[1,1,1]\n[render]\nspread=3\n[[light]]\nposition=[0,0,0]\ncolor=[1,1,1]\n",
        // Plain, but the checks refuse it: the same error at the same place.
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[render]\nmode = 0x102\n",
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[[object]]\nkind = \"cube\"\ncolor = [1, 1, 1]\n",
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[[object]]\nkind = \"sphere\"\ncolor = [1, 1, 1]\nnormal = [0, 0, 1]\n",
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[[object]]\nkind = \"plane\"\ncolor = [1, 1, 1]\nnormal = [0, 0, 1]\n",
        "camera = [0, 0, 0]\nambient = [0, 0, 0]\n[render]\nfeatures = [\"glow\"]\n",
    ] {
        plain.push(variant.to_string());
        plain.push(format!("{variant}{sphere}"));
    }
    plain.push(format!(
        "{head}{}",
        "[[light]]\nposition = [0, 0, 0]\ncolor = [1, 1, 1]\n".repeat(11)
    ));
    for src in &plain {
        parses_as_whole(src, true).ok();
        checks_as_whole(src).ok();
    }
}

#[test]
fn files_that_are_not_plain_are_read_by_toml() {
    let head = "camera = [0, -100, 0]\nambient = [1, 2, 3]\n";
    for rest in [
        "render.spread = 3\n",
        "[render]\nspread = 3\n[render]\nsearch = 3\n",
        "[render]\nspread = 3\nspread = 4\n",
        "[render]\nspread = 3.0\n",
        "[render]\nzoom = 3\n",
        "[render.extra]\n",
        "[[render]]\n",
        "light = [{ position = [0, 0, 0], color = [1, 1, 1] }]\n",
        "[[light]]\nposition = [0, 0, 0]\n",
        "[[light]]\nposition = [0, 0]\ncolor = [1, 1, 1]\n",
        "[[light]]\nposition = [0, 0, 0, 0]\ncolor = [1, 1, 1]\n",
        "[[light]]\nposition = [[0], 0, 0]\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = \"sphere\"\ncenter = [0, 9, 0]\nradius = 9223372036854775808\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = \"sphere\"\ncenter = [0, 9, 0]\nradius = inf\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = \"sphere\"\ncenter = [0, 9, 0]\nradius = 1e999\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = \"sphere\"\ncenter = [0, 9, 0]\nradius = 1979-05-27\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = \"sphere\"\ncenter = [0, 9, 0]\nradius = 1\n",
        "[[object]]\ncenter = [0, 9, 0]\nradius = 1\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = 3\ncolor = [1, 1, 1]\n",
        "[[object]]\nkind = \"sphere\"\nmake_shadow = 1\ncolor = [1, 1, 1]\n",
        "[object]\nkind = \"sphere\"\ncolor = [1, 1, 1]\n",
        "object = []\n",
        "camera = [0, 0, 0]\n",
        "\"camera\" = [0, 0, 0]\n",
        "[[object]]\nkind = \"sphere\"\ncolor = [1, 1, 1]\n[[object.extra]]\n",
        "x = 1979-05-27T07:32:00Z\n",
        "bad = [1, 2\n",
        "[render\n",
        "= 3\n",
    ] {
        parses_as_whole(&format!("{head}{rest}"), false).ok();
    }
    parses_as_whole("ambient = [1, 2, 3]\n", false).ok();
    parses_as_whole("", false).ok();
}

#[test]
fn pieces_that_do_not_mean_the_whole_file_are_not_used() {
    // A table after the objects: not in a piece of objects only.
    let late = long_scene("", 2000, "[[object]]") + "[render]\nspread = 3\n";
    assert_eq!(parses_as_whole(&late, false).unwrap().render.spread, 3);
    // A static array `object` before the headers: the whole file is
    // an error, and so is the parse.
    let fixed = long_scene(
        "object = [{ kind = \"sphere\", center = [0, 9, 0], radius = 1, color = [1, 1, 1] }]\n",
        2000,
        "[[object]]",
    );
    assert!(parses_as_whole(&fixed, false).is_err());
    // A header line inside a multi-line string, where the file would be
    // cut: the first piece does not read, and the error is the whole
    // file's (an unknown kind).
    let mut quoted = long_scene("", 2000, "[[object]]");
    let at = second_half_header(&quoted).unwrap();
    quoted.insert_str(at + "[[object]]\n".len(), "\"\"\"\n");
    let kind = quoted[..at].rfind("kind = \"sphere\"").unwrap() + "kind = ".len();
    quoted.insert_str(kind, "\"\"");
    assert!(read_direct(&quoted[..at + 2], 0, direct::Part::Head, 0).is_none());
    assert!(parses_as_whole(&quoted, false).is_err());
}

#[test]
fn an_error_in_a_piece_is_reported_at_its_place_in_the_whole_file() {
    let mut src = long_scene("", 2000, "[[object]]");
    let at = src.rfind("radius = 2").unwrap();
    src.replace_range(at..at + "radius = 2".len(), "radius = \"x\"");
    let line = src[..at].matches('\n').count() + 1;
    assert!(line > 10_000);
    match Scene::parse(&src, "t.toml").unwrap_err() {
        SceneError::Invalid { line: l, .. } => assert_eq!(l, line),
        e => panic!("{e}"),
    }
    // A value the checks reject, far into the second piece.
    let mut src = long_scene("", 2000, "[[object]]");
    let at = src.rfind("kind = \"sphere\"").unwrap();
    src.replace_range(at..at + "kind = \"sphere\"".len(), "kind = \"cube\"");
    let line = src[..at].matches('\n').count() + 1;
    match Scene::parse(&src, "t.toml").unwrap_err() {
        SceneError::Invalid {
            line: l, message, ..
        } => {
            assert_eq!(l, line);
            assert!(message.contains("cube"), "{message}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn reference_toml_is_figure1() {
    assert_eq!(
        Scene::parse(FIGURE1, "ray1.toml").unwrap(),
        Scene::figure1()
    );
}

#[test]
fn defaults_are_the_originals() {
    let s = Scene::parse(
        "camera = [0, 0, 0]\nambient = [1, 2, 3]\n[[object]]\nkind = \"sphere\"\ncenter = [0, 5, 0]\nradius = 1\ncolor = [1, 1, 1]\n",
        "t.toml",
    )
    .unwrap();
    assert_eq!(s.render, RenderSettings::default());
    assert_eq!(s.render.spread, 0);
    assert_eq!(s.render.search, 1);
    let o = s.objects[0];
    assert_eq!(
        (o.rd, o.rs, o.rr, o.max_ref, o.make_shadow),
        (0.9, 0.0, 0.0, 0, true)
    );
}

fn error_of(src: &str) -> (usize, usize, String) {
    match Scene::parse(src, "bad.toml").unwrap_err() {
        SceneError::Invalid {
            line,
            column,
            message,
            ..
        } => (line, column, message),
        e => panic!("{e}"),
    }
}

#[test]
fn errors_name_line_and_column() {
    let (l, c, m) = error_of("camera = [0, 0, 0]\nambient = [0, 0, 0]\nzoom = 3\n");
    assert_eq!((l, c), (3, 1));
    assert!(m.contains("unknown field `zoom`"), "{m}");
    let (l, c, m) = error_of("camera = [0, 0, 0]\nambient = [0, \"x\", 0]\n");
    assert_eq!(l, 2);
    assert!(c > 1);
    assert!(m.contains("number"), "{m}");
    let (l, _, m) = error_of("camera = [0, 0, 0]\nambient = [0, 0, 0]\n[render]\nmode = 0x102\n");
    assert_eq!(l, 4);
    assert!(m.contains("16-colour"), "{m}");
    let (_, _, m) = error_of("camera = [0, 0, nan]\nambient = [0, 0, 0]\n");
    assert!(m.contains("finite"), "{m}");
    let (l, _, m) = error_of("camera = [0, 0, 0]\nambient = [0, 0, 0]\n[render]\nmode = 0x108\n");
    assert_eq!(l, 4);
    assert!(m.contains("not a VESA mode"), "{m}");
    let (l, c, m) = error_of("camera = [0, 0, 0]\ncamera = [0, 0, 0]\n");
    assert_eq!((l, c), (2, 1));
    assert_eq!(m, "duplicate key (`camera`)");
}

#[test]
fn more_than_ten_lights_is_an_error() {
    let mut src = String::from("camera = [0, 0, 0]\nambient = [0, 0, 0]\n");
    for _ in 0..11 {
        src.push_str("[[light]]\nposition = [0, 0, 0]\ncolor = [1, 1, 1]\n");
    }
    let (l, _, m) = error_of(&src);
    assert_eq!(l, 3 + 10 * 3);
    assert!(m.contains("at most 10"), "{m}");
}

#[test]
fn numbers_round_once_to_f32() {
    let s = Scene::parse("camera = [0.1, 0, 0]\nambient = [0, 0, 0]\n", "t.toml").unwrap();
    assert_eq!(s.world::<f32>().camera[0], 0.1f32);
    assert_eq!(s.world::<f64>().camera[0], 0.1f64);
}

#[test]
fn mode_and_feature_errors_are_typed_with_the_old_messages() {
    assert_eq!(check_mode(0x101), Ok(0x101));
    assert_eq!(check_mode(0x102), Err(ModeError::SixteenColors(0x102)));
    assert_eq!(check_mode(0x108), Err(ModeError::NotVesa(0x108)));
    assert_eq!(
        ModeError::SixteenColors(0x102).to_string(),
        "mode 0x102 is a 16-colour mode; RAY draws only in the 256-colour modes 0x100, 0x101, 0x103, 0x105, 0x107"
    );
    assert_eq!(
        ModeError::NotVesa(-1).to_string(),
        format!("mode {:#x} is not a VESA mode 0x100-0x107 (RAY draws in 0x100, 0x101, 0x103, 0x105, 0x107)", -1i64)
    );
    let e = parse_features(["diffuse", "glow\u{7}"]).unwrap_err();
    assert_eq!(e, FeatureError("glow\u{7}".to_string()));
    assert_eq!(
        e.to_string(),
        format!(
            "unknown feature `{}`, expected diffuse, specular, shadow or reflections",
            quote("glow\u{7}")
        )
    );
}

#[test]
fn mutated_files_parse_as_toml_reads_them() {
    // Seeded edits of a plain file: whatever the direct reader accepts
    // must be what `toml` reads, and the rest is `toml`'s (a scene or
    // the same error).
    let base = include_str!("../../scenes/many-16.toml");
    let lines: Vec<&str> = base.lines().collect();
    let pieces = [
        "[",
        "]",
        "\"",
        "'",
        "=",
        ".",
        ",",
        "#",
        "\n",
        " ",
        "0",
        "-",
        "_",
        "e",
        "+",
        "x",
        "{",
        "}",
        "\"\"\"",
        "1.5",
        "nan",
        "inf",
        "true",
        "kind",
        "render",
        "[[object]]",
        "[[light]]",
        "[render]",
        "object",
        "radius = 1",
        "max_ref = 2",
        "features = [\"all\"]",
    ];
    let mut rng = fastrand::Rng::with_seed(15);
    let (mut direct, mut cases) = (0, 0);
    for _ in 0..3000 {
        let mut src = base.to_string();
        for _ in 0..rng.usize(1..3) {
            let at = rng.usize(0..=src.len());
            let at = (0..=at).rev().find(|&a| src.is_char_boundary(a)).unwrap();
            match rng.u8(0..4) {
                0 => src.insert_str(at, pieces[rng.usize(0..pieces.len())]),
                1 => {
                    let end = (at + rng.usize(1..8)).min(src.len());
                    if let Some(end) = (end..=src.len()).find(|&e| src.is_char_boundary(e)) {
                        src.replace_range(at..end, "");
                    }
                }
                2 => {
                    let line = lines[rng.usize(0..lines.len())];
                    let nl = src[at..].find('\n').map_or(src.len(), |n| at + n + 1);
                    src.insert_str(nl, &format!("{line}\n"));
                }
                _ => {
                    let line = lines[rng.usize(0..lines.len())];
                    src.insert_str(at, line.get(..1).unwrap_or("\n"));
                }
            }
        }
        cases += 1;
        if read_plain(&src).is_some() {
            direct += 1;
        }
        let parsed = Scene::parse(&src, "t.toml");
        match (&parsed, whole(&src)) {
            (Ok(p), Ok(w)) => assert_eq!(*p, w, "{src}"),
            (Err(p), Err(w)) => assert_eq!(p.to_string(), w.to_string(), "{src}"),
            (p, w) => panic!("parse {p:?}, whole file {w:?}:\n{src}"),
        }
    }
    // Both readers had their share.
    assert!(direct > cases / 20 && direct < cases, "{direct} of {cases}");
}
