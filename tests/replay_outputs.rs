//! `vesaray replay` without a window: `--screen-png --at`, `--log` and
//! `--gif`, on recordings of Figure 1 made here headlessly, against the
//! fixtures (`ray1.log`, `ray1.vram`, `ray1.dac`) and `render --screen-png`.

#[allow(dead_code)]
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vesaray::live::cost::CostModel;
use vesaray::live::record::RecordReader;
use vesaray::ray::raytrace::Ending;

/// A file of `fixtures/ray1`.
fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(common::fixture(&format!("ray1/{name}"))).unwrap()
}

/// Records Figure 1 as `play` does (metered) into `path`.
fn record(path: &Path, ending: Ending) {
    common::record_figure1(path, ending);
}

fn vesaray(args: &[&std::ffi::OsStr], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn rgb(path: &Path) -> Vec<u8> {
    image::open(path).unwrap().to_rgb8().into_raw()
}

/// A 6-bit DAC value as the screen shows it.
fn c(v: u8) -> u8 {
    (v << 2) | (v >> 4)
}

/// The picture of indices `vram` through the 6-bit `dac`, R, G, B.
fn through(vram: &[u8], dac: &[u8]) -> Vec<u8> {
    vram.iter()
        .flat_map(|&i| (0..3).map(move |k| c(dac[3 * i as usize + k])))
        .collect()
}

/// Figure 1 recorded as `play` records it (ending with the palette bands)
/// and as a run with a file records it; `render --screen-png`.
struct Fig1 {
    dir: PathBuf,
    interactive: PathBuf,
    file: PathBuf,
    rendered: Vec<u8>,
}

fn fig1(name: &str) -> Fig1 {
    let dir = common::scratch(name);
    let interactive = dir.join("play.rec");
    let file = dir.join("file.rec");
    record(&interactive, Ending::Interactive);
    record(&file, Ending::File);
    let png = dir.join("render.png");
    ok(&vesaray(
        &["render".as_ref(), "--screen-png".as_ref(), png.as_os_str()],
        &dir,
    ));
    let rendered = rgb(&png);
    Fig1 {
        dir,
        interactive,
        file,
        rendered,
    }
}

#[test]
fn screen_png_at_each_moment() {
    let f = fig1("at");
    let vram = fixture("ray1.vram");
    let dac = fixture("ray1.dac");
    assert_eq!(f.rendered, through(&vram, &dac));
    let at = |rec: &Path, moment: Option<&str>| -> Vec<u8> {
        let png = f.dir.join("at.png");
        let mut args = vec![
            "replay".as_ref(),
            rec.as_os_str(),
            "--screen-png".as_ref(),
            png.as_os_str(),
        ];
        if let Some(m) = moment {
            args.extend([std::ffi::OsStr::new("--at"), std::ffi::OsStr::new(m)]);
        }
        let out = vesaray(&args, &f.dir);
        ok(&out);
        assert_eq!(String::from_utf8_lossy(&out.stdout), "Colors used : 255\n");
        rgb(&png)
    };
    // The default is the picture, not the palette bands `play` ends with.
    assert_eq!(at(&f.interactive, None), f.rendered);
    assert_eq!(at(&f.interactive, Some("picture")), f.rendered);
    assert_eq!(at(&f.file, None), f.rendered);
    // The palette bands: entry i on rows i*480/256 ..
    let bands = at(&f.interactive, Some("palette"));
    let band_vram: Vec<u8> = (0..480usize)
        .flat_map(|y| {
            let i = (0..256).rev().find(|&i| i * 480 / 256 <= y).unwrap() as u8;
            std::iter::repeat_n(i, 640)
        })
        .collect();
    assert_eq!(bands, through(&band_vram, &dac));

    // call:N is the screen after line N of the log (the mode set and the
    // black palette come first): the DAC as the log's loads and
    // activations leave it, the rows written so far.
    let log = String::from_utf8(fixture("ray1.log")).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    let row200 = lines.iter().position(|l| *l == "row 200").unwrap();
    for upto in [row200 + 1, 1, lines.len() - 1] {
        let mut memory = [[0u8; 3]; 256];
        let mut shown = vec![0u8; 768];
        let mut rows = 0;
        for l in &lines[..upto] {
            let w: Vec<&str> = l.split(' ').collect();
            match w[0] {
                "load" => {
                    let n = |k: usize| w[k].parse::<i32>().unwrap() as u8;
                    memory[n(1) as usize] = [n(2), n(3), n(4)];
                }
                "activate" => shown = memory.iter().flatten().copied().collect(),
                _ => rows += 1,
            }
        }
        let mut partial = vram.clone();
        partial[rows * 640..].fill(0);
        let moment = format!("call:{}", upto + 2);
        assert_eq!(
            at(&f.file, Some(&moment)),
            through(&partial, &shown),
            "{moment}"
        );
        if upto == row200 + 1 {
            assert_eq!(
                at(&f.interactive, Some("row:200")),
                through(&partial, &shown)
            );
        }
    }

    // Moments the run never reaches: exit 2, no file.
    for (rec, moment, said) in [
        (&f.file, "palette", "never shows the palette"),
        (&f.file, "call:9999", "has 766 calls, not 9999"),
        (&f.file, "row:480", "never writes row 480"),
    ] {
        let png = f.dir.join("never.png");
        let out = vesaray(
            &[
                "replay".as_ref(),
                rec.as_os_str(),
                "--screen-png".as_ref(),
                png.as_os_str(),
                "--at".as_ref(),
                moment.as_ref(),
            ],
            &f.dir,
        );
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(said), "{err}");
        assert!(!png.exists());
    }
    let out = vesaray(
        &[
            "replay".as_ref(),
            f.file.as_os_str(),
            "--screen-png".as_ref(),
            "x.png".as_ref(),
            "--at".as_ref(),
            "call:0".as_ref(),
        ],
        &f.dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&f.dir);
}

#[test]
fn log_is_the_reference_call_log_with_the_other_calls() {
    let dir = common::scratch("log");
    let (file, interactive) = (dir.join("file.rec"), dir.join("play.rec"));
    record(&file, Ending::File);
    record(&interactive, Ending::Interactive);
    let reference = String::from_utf8(fixture("ray1.log")).unwrap();
    assert_eq!(reference.lines().count(), 762);
    let log = |rec: &Path| {
        let out = vesaray(
            &["replay".as_ref(), rec.as_os_str(), "--log".as_ref()],
            &dir,
        );
        ok(&out);
        String::from_utf8(out.stdout).unwrap()
    };
    let want = format!("setmode 257\nblackpalette\n{reference}beep\nclose\n");
    assert_eq!(log(&file), want);
    let want = format!(
        "setmode 257\nblackpalette\n{reference}beep\nwaitkey\nshowpalette\nwaitkey\nclose\n"
    );
    assert_eq!(log(&interactive), want);
    // The lines of the reference log, filtered out, are the file byte for
    // byte.
    let only: String = log(&file)
        .lines()
        .filter(|l| l.starts_with("load ") || l.starts_with("row ") || *l == "activate")
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(only.as_bytes(), fixture("ray1.log"));
    // A damaged recording: the error names the file and offset, exit 2.
    let mut bytes = std::fs::read(&file).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 3);
    let cut = dir.join("cut.rec");
    std::fs::write(&cut, &bytes).unwrap();
    let out = vesaray(
        &["replay".as_ref(), cut.as_os_str(), "--log".as_ref()],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("byte {}", n - 5)), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The frames of a GIF: (delay, local palette, composited R, G, B).
fn gif_frames(path: &Path) -> Vec<(u16, Vec<u8>, Vec<u8>)> {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (decoder.width() as usize, decoder.height() as usize);
    let mut screen = vec![0u8; w * h * 3];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let palette = frame.palette.clone().expect("a local palette");
        assert_eq!(palette.len(), 768);
        assert_eq!(frame.left, 0);
        assert_eq!(frame.width as usize, w);
        let top = frame.top as usize;
        for (k, &i) in frame.buffer.iter().enumerate() {
            let at = (top * w + k) * 3;
            screen[at..at + 3].copy_from_slice(&palette[3 * i as usize..3 * i as usize + 3]);
        }
        frames.push((frame.delay, palette, screen.clone()));
    }
    frames
}

#[test]
fn gif_of_the_run() {
    let f = fig1("gif");
    let dac = fixture("ray1.dac");
    let dac8: Vec<u8> = dac.iter().map(|&v| c(v)).collect();
    let write = |rec: &Path, extra: &[&str]| {
        let gif = f.dir.join("run.gif");
        let mut args = vec![
            "replay".as_ref(),
            rec.as_os_str(),
            "--gif".as_ref(),
            gif.as_os_str(),
        ];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        let out = vesaray(&args, &f.dir);
        ok(&out);
        gif_frames(&gif)
    };
    let frames = write(&f.interactive, &[]);
    // The estimate of the run at 20x, in frames of 1/10 s.
    let summary = RecordReader::open(&f.interactive)
        .unwrap()
        .summarize()
        .unwrap();
    let seconds = CostModel::I486DX_33.seconds(&summary.work) / 20.0;
    let ticks = (seconds * 10.0).ceil() as u64;
    let total: u64 = frames.iter().map(|f| u64::from(f.0)).sum();
    assert_eq!(total, ticks * 10 + 600, "{seconds}");
    assert!(
        frames.len() > 20 && frames.len() as u64 <= ticks + 2,
        "{}",
        frames.len()
    );
    // Black first; every frame's palette is the DAC of its moment (at
    // first the black palette with the colour `load 1 10 10 10` of the
    // log, Figure 1's at the end).
    assert!(frames[0].2.iter().all(|&v| v == 0));
    let mut first = vec![0u8; 768];
    first[3..6].fill(c(10));
    assert_eq!(frames[0].1, first);
    let n = frames.len();
    let (picture, bands) = (&frames[n - 2], &frames[n - 1]);
    assert_eq!((picture.0, bands.0), (300, 300));
    assert_eq!(picture.2, f.rendered);
    assert_eq!(picture.1, dac8);
    assert_eq!(bands.1, dac8);
    assert_ne!(bands.2, picture.2);
    // The frames before show the rows coming in: each no fewer lit rows.
    let lit = |rgb: &[u8]| {
        rgb.chunks(640 * 3)
            .filter(|r| r.iter().any(|&v| v != 0))
            .count()
    };
    for pair in frames[..n - 1].windows(2) {
        assert!(lit(&pair[0].2) <= lit(&pair[1].2));
    }
    // The image crate's decoder reads it too, to the same last picture.
    use image::AnimationDecoder;
    let file = std::io::BufReader::new(std::fs::File::open(f.dir.join("run.gif")).unwrap());
    let decoded = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(decoded.len(), n);
    let rgba = decoded[n - 2].buffer();
    let last: Vec<u8> = rgba
        .pixels()
        .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
        .collect();
    assert_eq!(last, f.rendered);

    // Fewer frames per second, a faster speed: fewer frames, the same end.
    let slow = write(&f.interactive, &["--fps", "2", "--speed", "80x"]);
    assert!(slow.len() < n, "{} {n}", slow.len());
    assert_eq!(slow[slow.len() - 2].2, f.rendered);
    // A run with a file ends on the picture; instant is just the picture.
    let file = write(&f.file, &["--speed", "instant"]);
    assert_eq!(file.len(), 1);
    assert_eq!((file[0].0, &file[0].2), (300, &f.rendered));

    // `render --gif` needs no recording: the same GIF, byte for byte, as
    // the replay of a recording of the same run, with the other outputs.
    for extra in [vec![], vec!["--speed", "5x", "--fps", "25"]] {
        write(&f.file, &extra);
        let replayed = std::fs::read(f.dir.join("run.gif")).unwrap();
        let (gif, png) = (f.dir.join("render.gif"), f.dir.join("render2.png"));
        let mut args = vec![
            "render".as_ref(),
            "--gif".as_ref(),
            gif.as_os_str(),
            "--screen-png".as_ref(),
            png.as_os_str(),
        ];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        let out = vesaray(&args, &f.dir);
        ok(&out);
        assert_eq!(String::from_utf8_lossy(&out.stdout), "Colors used : 255\n");
        assert_eq!(std::fs::read(&gif).unwrap(), replayed, "{extra:?}");
        assert_eq!(rgb(&png), f.rendered);
        let frames = gif_frames(&gif);
        assert_eq!(frames.last().unwrap().2, f.rendered);
    }
    // The GIF may not be another output.
    let out = vesaray(
        &[
            "render".as_ref(),
            "--gif".as_ref(),
            "same".as_ref(),
            "--tga".as_ref(),
            "same".as_ref(),
        ],
        &f.dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(!f.dir.join("same").exists());
    let _ = std::fs::remove_dir_all(&f.dir);
}

/// `replay --screen-png --gif` reads its recording once: given a named
/// pipe that carries the recording once, it writes both files, the same
/// bytes as from the regular file. (Reading it a second time, as the
/// replay of 80672de did, waits for a writer that never comes: killed
/// after a minute, the test fails.)
#[cfg(unix)]
#[test]
fn screen_png_and_gif_read_the_recording_once() {
    use std::time::{Duration, Instant};
    let dir = common::scratch("once");
    let (rec, fifo) = (dir.join("file.rec"), dir.join("pipe.rec"));
    record(&rec, Ending::File);
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let outputs = |input: &Path, stem: &str| {
        let (png, gif) = (
            dir.join(format!("{stem}.png")),
            dir.join(format!("{stem}.gif")),
        );
        let mut child = Command::new(env!("CARGO_BIN_EXE_vesaray"))
            .args(["replay".as_ref(), input.as_os_str()])
            .args(["--screen-png".as_ref(), png.as_os_str()])
            .args(["--gif".as_ref(), gif.as_os_str()])
            .current_dir(&dir)
            .env_remove("DISPLAY")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if start.elapsed() > Duration::from_secs(60) {
                let _ = child.kill();
                let _ = child.wait();
                panic!("replay of {} still running after 60 s", input.display());
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        assert!(status.success(), "{status}");
        (std::fs::read(png).unwrap(), std::fs::read(gif).unwrap())
    };
    let want = outputs(&rec, "file");
    let bytes = std::fs::read(&rec).unwrap();
    let pipe = fifo.clone();
    // Writes the recording into the pipe once (the open waits for the
    // reader); never joined, so a replay that does not read it cannot
    // hold the test.
    std::thread::spawn(move || std::fs::write(pipe, bytes));
    assert!(outputs(&fifo, "pipe") == want, "the outputs differ");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An option the chosen outputs would ignore is a usage error (exit 2)
/// and nothing is written: `--at`, `--speed`, `--hold` and `--scale`
/// with `--log`; `--hold` and `--scale` without a window; `--speed` with
/// `--screen-png` alone.
#[test]
fn options_the_outputs_ignore_are_usage_errors() {
    let dir = common::scratch("ignored");
    let rec = dir.join("file.rec");
    record(&rec, Ending::File);
    let png = dir.join("s.png");
    let cases: [&[&str]; 8] = [
        &["--log", "--at", "row:3"],
        &["--log", "--speed", "4x"],
        &["--log", "--hold", "1"],
        &["--log", "--scale", "2"],
        &["--screen-png", "s.png", "--hold", "1"],
        &["--screen-png", "s.png", "--scale", "2"],
        &["--screen-png", "s.png", "--speed", "4x"],
        &["--gif", "s.png", "--scale", "2"],
    ];
    for case in cases {
        let mut args: Vec<&std::ffi::OsStr> = vec!["replay".as_ref(), rec.as_os_str()];
        args.extend(case.iter().map(std::ffi::OsStr::new));
        let out = vesaray(&args, &dir);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{case:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stdout.is_empty(), "{case:?}");
        assert!(!png.exists(), "{case:?} wrote its output");
    }
    // The same outputs without the ignored option run.
    ok(&vesaray(
        &[
            "replay".as_ref(),
            rec.as_os_str(),
            "--screen-png".as_ref(),
            png.as_os_str(),
            "--at".as_ref(),
            "row:3".as_ref(),
        ],
        &dir,
    ));
}
