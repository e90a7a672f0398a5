use super::*;
use crate::live::cost::MeteredRows;
use crate::ray::raytrace::{ray_trace, Ending, RayTraceError, RunSummary};
use crate::ray::trace::World;
use crate::scene::Scene;
use crate::vesa::CardConfig;

/// A display that keeps the frames it is shown and presses no key.
#[derive(Default)]
struct Film {
    frames: Vec<(Frame, String)>,
    script: Vec<(usize, Input)>,
    /// Press a key whenever the title asks for one.
    answer: bool,
}

impl Display for Film {
    fn show(&mut self, frame: &Frame, title: &str) -> Vec<Input> {
        self.frames.push((frame.clone(), title.to_string()));
        let n = self.frames.len();
        if self.answer && title.contains("press a key") {
            return vec![Input::Key];
        }
        self.script
            .iter()
            .filter(|(at, _)| *at == n)
            .map(|(_, i)| *i)
            .collect()
    }
}

fn options() -> PlayOptions {
    PlayOptions {
        speed: Speed::Instant,
        hold: Some(Duration::ZERO),
        save_dir: std::env::temp_dir(),
        capture_aspect: None,
        label: "test".into(),
        total_rows: 480,
        total_work: TotalWork::default(),
        rough_work: TotalWork::default(),
        verbose: false,
    }
}

/// A live run of the default card on `display`.
fn on_card<D: Display>(display: D, options: PlayOptions) -> Live<D> {
    Live::new(RaySvga::new(CardConfig::default()), display, options)
}

/// `scene`'s run of RAY on `live` from `rows`, waiting for keys as RAY1
/// does, without a TGA file.
fn interactive<D: Display>(
    scene: &Scene,
    rows: &mut impl RowSource<f32>,
    live: &mut Live<D>,
) -> Result<RunSummary, RayTraceError> {
    ray_trace(&scene.render, rows, live, &mut (), Ending::Interactive)
}

#[test]
fn live_run_is_byte_identical_and_ends_in_text_mode() {
    let scene = Scene::figure1();
    let world: World<f32> = scene.world();
    let mut live = on_card(Film::default(), options());
    let slot = live.work_slot();
    let mut rows = MeteredRows::new(&scene, &world, move |w| slot.set(Some(w)));
    let summary = interactive(&scene, &mut rows, &mut live).unwrap();
    assert_eq!(summary.colors_used, 255);
    assert!(!live.quit());
    let est = live.pacer().estimate_s();
    assert!((60.0..=180.0).contains(&est), "{est}");
    let film = &live.display().frames;
    // The first frame is the text screen, the last one too.
    assert_eq!(film[0].0.height, 400);
    assert_eq!(film.last().unwrap().0.height, 400);
    assert!(film.last().unwrap().1.contains("text mode"));
    assert_eq!(live.phase(), Phase::TextMode);
    // The frame shown at the first wait is the traced picture.
    let traced = film
        .iter()
        .rev()
        .find(|(_, t)| t.contains("| done"))
        .unwrap();
    let vram = std::fs::read("fixtures/ray1/ray1.vram").unwrap();
    let dac = std::fs::read("fixtures/ray1/ray1.dac").unwrap();
    let c = |v: u8| u32::from((v << 2) | (v >> 4));
    for (p, &i) in traced.0.pixels.iter().zip(&vram) {
        let e = &dac[3 * i as usize..3 * i as usize + 3];
        assert_eq!(*p, (c(e[0]) << 16) | (c(e[1]) << 8) | c(e[2]));
    }
    assert!(traced.1.contains("| row 480/480 |"), "{}", traced.1);
    assert!(traced.1.contains("486DX-33 1:24"), "{}", traced.1);
}

#[test]
fn space_pauses_and_s_saves_the_screen() {
    let scene = Scene::figure1();
    let world: World<f32> = scene.world();
    let dir = std::env::temp_dir().join(format!("vesaray-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let film = Film {
        script: vec![(3, Input::Pause), (5, Input::Save), (6, Input::Pause)],
        ..Film::default()
    };
    let mut opts = options();
    opts.save_dir = dir.clone();
    let mut live = on_card(film, opts);
    ray_trace(&scene.render, &mut &world, &mut live, &mut (), Ending::File).unwrap();
    let frames = &live.display().frames;
    assert!(frames[3].1.contains("PAUSED") && frames[4].1.contains("PAUSED"));
    assert!(!frames[6].1.contains("PAUSED"));
    assert_eq!(live.saved().len(), 1);
    let png = image::open(&live.saved()[0]).unwrap().to_rgb8();
    assert_eq!((png.width(), png.height()), (640, 480));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn escape_stops_the_run() {
    let scene = Scene::figure1();
    let world: World<f32> = scene.world();
    let film = Film {
        script: vec![(5, Input::Quit)],
        ..Film::default()
    };
    let mut live = on_card(film, options());
    let mut rows = Stoppable {
        inner: &world,
        quit: live.quit_flag(),
    };
    let stopped = interactive(&scene, &mut rows, &mut live);
    assert!(stopped.is_ok());
    assert!(live.quit());
    assert_eq!(live.display().frames.len(), 5);
}

#[test]
fn back_at_dos_prints_the_colours_and_the_prompt_on_the_text_screen() {
    let scene = Scene::figure1();
    let world: World<f32> = scene.world();
    let mut live = on_card(Film::default(), options());
    let summary = interactive(&scene, &mut &world, &mut live).unwrap();
    live.back_at_dos(&summary.colors_line());
    // Text memory at B800h, read through the machine as a DOS program
    // reads it: RAY's line, an empty line, the prompt.
    let pc = live.svga.machine_mut();
    let line = |pc: &mut crate::vesa::Machine, row: u16| -> String {
        (0..80)
            .map(|c| pc.read_u8(0xB800, (row * 80 + c) * 2) as char)
            .collect::<String>()
            .trim_end()
            .to_string()
    };
    assert_eq!(line(pc, 0), "Colors used : 255");
    assert_eq!(line(pc, 1), "");
    assert_eq!(line(pc, 2), "C:\\>");
    assert_eq!(pc.cursor(), (4, 2));
    // What the window was shown last is that screen, titled so.
    let (frame, title) = live.display().frames.last().unwrap();
    let card = &live.svga.machine().card;
    assert!((0..64).any(|r| *frame == screen::frame_at(card, r)));
    assert!(frame.pixels.iter().any(|&p| p != 0), "the text is drawn");
    assert!(title.contains("| text mode 80x25 |"), "{title}");
}

#[test]
fn key_waits_say_press_a_key_in_the_title() {
    let scene = Scene::figure1();
    let world: World<f32> = scene.world();
    // No --hold: each key wait shows frames until a key is pressed.
    let film = Film {
        answer: true,
        ..Film::default()
    };
    let mut opts = options();
    opts.hold = None;
    let mut live = on_card(film, opts);
    interactive(&scene, &mut &world, &mut live).unwrap();
    live.back_at_dos("Colors used : 255");
    let waits: Vec<&str> = live
        .display()
        .frames
        .iter()
        .map(|(_, t)| t.as_str())
        .filter(|t| t.contains("press a key"))
        .collect();
    assert_eq!(waits.len(), 3, "{waits:?}");
    assert!(waits[0].ends_with("| done | press a key"), "{}", waits[0]);
    assert!(
        waits[1].ends_with("| palette | press a key"),
        "{}",
        waits[1]
    );
    assert!(
        waits[2].ends_with("| text mode | press a key"),
        "{}",
        waits[2]
    );
}

#[test]
fn a_paced_run_shows_the_first_estimate_from_its_first_frame() {
    let mut opts = options();
    opts.speed = Speed::Times(1e6);
    // Another holder fills the rough total a little later, as the
    // background measurement does.
    let rough = opts.rough_work.clone();
    let filler = std::thread::spawn(move || {
        sleep(Duration::from_millis(100));
        let _ = rough.set(Work {
            pixels: 640 * 480,
            div: 84 * 33_000_000 / 73,
            ..Work::default()
        });
    });
    let mut live = on_card(Film::default(), opts);
    live.set_mode(0x101, 640, 480).unwrap();
    filler.join().unwrap();
    let first = &live.display().frames[0].1;
    let total = crate::live::cost::Clock(
        crate::live::cost::CostModel::I486DX_33.seconds(live.options.rough_work.get().unwrap()),
    );
    assert!(
        first.contains(&format!("486DX-33 0:00 of ~{total} (0%)")),
        "{first}"
    );
}

#[test]
fn escape_during_the_beep_flash_shows_nothing_more() {
    let scene = Scene::figure1();
    let world: World<f32> = scene.world();
    // Esc at the first flash frame (the first title saying `done`).
    struct QuitAtFlash(Vec<String>);
    impl Display for QuitAtFlash {
        fn show(&mut self, _: &Frame, title: &str) -> Vec<Input> {
            self.0.push(title.to_string());
            if title.contains("| done") {
                vec![Input::Quit]
            } else {
                Vec::new()
            }
        }
    }
    let mut live = on_card(QuitAtFlash(Vec::new()), options());
    interactive(&scene, &mut &world, &mut live).unwrap();
    assert!(live.quit());
    let titles = &live.display().0;
    assert!(titles.last().unwrap().contains("| done"));
    assert_eq!(titles.iter().filter(|t| t.contains("| done")).count(), 1);
}

/// A display that answers each title asking for a key with `answer`
/// (and then a key), keeping the titles.
struct Answer(Vec<String>, Vec<Input>);

impl Display for Answer {
    fn show(&mut self, _: &Frame, title: &str) -> Vec<Input> {
        self.0.push(title.to_string());
        if title.contains("press a key") {
            return self.1.pop().into_iter().collect();
        }
        Vec::new()
    }
}

#[test]
fn any_key_ends_a_key_wait_and_pause_is_its_own_key() {
    let mut opts = options();
    opts.hold = None;
    opts.speed = Speed::Dx33;
    // Pause, then (after P resumes it) a speed key: neither ends the wait;
    // then the plain key does (Space is one, as the window reports it).
    let script = vec![Input::Key, Input::Faster, Input::Pause, Input::Pause];
    let mut live = on_card(Answer(Vec::new(), script), opts);
    live.set_mode(0x101, 640, 480).unwrap();
    live.wait_key();
    let titles = &live.display().0;
    let waits = titles.iter().filter(|t| t.contains("press a key")).count();
    assert!(waits >= 3, "{titles:?}");
    assert!(
        titles.iter().any(|t| t.contains("PAUSED (P)")),
        "{titles:?}"
    );
    assert!(titles.last().unwrap().contains("| 2x"), "{titles:?}");
    assert!(!live.quit());
}

#[test]
fn a_speed_key_shows_in_the_title_at_once_and_is_recorded() {
    let mut opts = options();
    opts.speed = Speed::Dx33;
    let film = Film {
        script: vec![(2, Input::Slower)],
        ..Film::default()
    };
    let mut live = on_card(film, opts);
    let changes = live.speed_changes();
    live.set_mode(0x101, 640, 480).unwrap();
    live.set_mode(0x101, 640, 480).unwrap();
    let titles: Vec<&str> = live
        .display()
        .frames
        .iter()
        .map(|(_, t)| t.as_str())
        .collect();
    assert!(titles[1].contains("| 486dx33"), "{titles:?}");
    assert!(
        titles[2].contains("486SX-25") && titles[2].contains("| 486sx25"),
        "{titles:?}"
    );
    assert_eq!(changes.take(), Some(Speed::Sx25));
}

#[test]
fn seek_keys_are_keys_in_a_traced_run() {
    let mut opts = options();
    opts.hold = None;
    let mut live = on_card(Answer(Vec::new(), vec![Input::Seek(Seek::End)]), opts);
    live.set_mode(0x101, 640, 480).unwrap();
    live.wait_key();
    assert!(live.take_seeks().is_empty());
}
