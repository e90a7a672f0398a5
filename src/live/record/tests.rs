use super::*;
use std::cell::Cell;
use std::io::Read;
use std::rc::Rc;

fn mode101() -> Event {
    Event::Call(Call::SetMode {
        mode: 0x101,
        width: 640,
        height: 480,
    })
}

fn row(y: u16) -> Event {
    Event::Call(Call::Row {
        x: 0,
        y,
        bytes: (0..640).map(|i| (i + y as usize) as u8).collect(),
    })
}

/// A short recording of every kind of event (shared with
/// [`crate::live::call_listing`]'s tests).
pub(crate) fn sample() -> Recording {
    Recording {
        card: CardConfig::default(),
        events: vec![
            mode101(),
            Event::Call(Call::LoadBlackPalette),
            Event::Call(Call::Activate),
            Event::Call(Call::LoadColor(1, 10, 10, -1)),
            Event::Cost(Work {
                pixels: 3,
                add: 1 << 30,
                ..Work::default()
            }),
            Event::Call(Call::Row {
                x: 0,
                y: 0,
                bytes: vec![1, 2, 3],
            }),
            Event::Call(Call::Beep),
            Event::Call(Call::WaitKey),
            Event::Call(Call::ShowPalette),
            Event::Call(Call::WaitKey),
            Event::Call(Call::Close),
            Event::End(255),
        ],
    }
}

/// `events` between the header of the default card and nothing.
fn bytes_of(events: Vec<Event>) -> Vec<u8> {
    Recording {
        card: CardConfig::default(),
        events,
    }
    .to_bytes()
}

/// The error of reading `bytes` through, as a message.
fn error_of(bytes: &[u8]) -> String {
    match Recording::parse(bytes, Path::new("rec.bin")) {
        Ok(r) => panic!("accepted: {:?}", &r.events[..r.events.len().min(4)]),
        Err(e) => e.to_string(),
    }
}

/// The sample with `event` in place of the record at `index`.
fn with(index: usize, event: Option<Event>) -> Vec<Event> {
    let mut events = sample().events;
    match event {
        Some(e) => events.insert(index, e),
        None => {
            events.remove(index);
        }
    }
    events
}

/// The byte offset of record `index` of `events`.
fn offset_of(events: &[Event], index: usize) -> usize {
    bytes_of(events[..index].to_vec()).len()
}

#[test]
fn events_round_trip() {
    let r = sample();
    let bytes = r.to_bytes();
    assert_eq!(&bytes[..8], b"VESAREC\x1a");
    assert_eq!(Recording::parse(&bytes, Path::new("t")).unwrap(), r);
    assert_eq!(r.colors_used(), Some(255));
    assert_eq!(r.traced_rows(), 1);
    let s = RecordReader::new(&bytes[..], Path::new("t"))
        .unwrap()
        .summarize()
        .unwrap();
    assert_eq!((s.mode, s.width, s.height), (0x101, 640, 480));
    assert_eq!((s.traced_rows, s.colors_used), (1, 255));
    assert_eq!(s.work.add, 1 << 30);
}

#[test]
fn damaged_files_are_clear_errors() {
    let bytes = sample().to_bytes();
    let e = error_of(&bytes[..bytes.len() - 2]);
    assert!(e.contains("stops inside a end (FFh) record"), "{e}");
    let e = error_of(b"PNG...");
    assert!(e.contains("not a vesaray recording"), "{e}");
    let mut v2 = bytes.clone();
    v2[8] = 2;
    let e = error_of(&v2);
    assert!(e.contains("version 2"), "{e}");
    let mut extra = bytes.clone();
    extra.push(0);
    let e = error_of(&extra);
    assert!(
        e.contains(&format!("byte {}: data after the end record", bytes.len())),
        "{e}"
    );
    let mut tag = bytes[..25].to_vec();
    tag.push(0x77);
    let e = error_of(&tag);
    assert!(e.contains("byte 25: unknown record tag 77h"), "{e}");
    let e = error_of(&bytes[..25]);
    assert!(
        e.contains("byte 25: the recording has no end record"),
        "{e}"
    );
}

#[test]
fn every_truncation_names_the_record_it_cuts() {
    let r = sample();
    let bytes = r.to_bytes();
    let starts: Vec<usize> = (0..r.events.len())
        .map(|i| offset_of(&r.events, i))
        .collect();
    for cut in 18..bytes.len() {
        let e = error_of(&bytes[..cut]);
        // The record the cut falls in (or the one that would follow).
        let start = starts.iter().rev().find(|&&s| s <= cut).unwrap();
        assert!(
            e.starts_with(&format!("rec.bin: byte {start}: ")),
            "{cut}: {e}"
        );
        assert!(
            e.contains("stops inside") || e.contains("no end record"),
            "{cut}: {e}"
        );
    }
    for cut in 0..18 {
        assert!(Recording::parse(&bytes[..cut], Path::new("r")).is_err());
    }
}

#[test]
fn impossible_mode_sets_are_refused_with_their_offset() {
    let cases = [
        (0x101, 640, 0, "zero size (640x0)"),
        (0x101, 0, 480, "zero size (0x480)"),
        (
            0x100,
            640,
            23831,
            "640x23831 for mode 0x100, which is 640x400",
        ),
        (0x101, 640, 400, "640x400 for mode 0x101, which is 640x480"),
        (0x13, 320, 200, "mode 0x13 is not a VESA mode"),
        (0x102, 800, 600, "16-colour planar mode"),
    ];
    for (mode, width, height, said) in cases {
        let mut events = sample().events;
        events[0] = Event::Call(Call::SetMode {
            mode,
            width,
            height,
        });
        let e = error_of(&bytes_of(events));
        assert!(e.starts_with("rec.bin: byte 18: "), "{e}");
        assert!(e.contains(said), "{e}");
    }
    // A mode the recorded card has too little memory for.
    let mut r = sample();
    r.card = CardConfig::new(512, 64).unwrap();
    r.events[0] = Event::Call(Call::SetMode {
        mode: 0x105,
        width: 1024,
        height: 768,
    });
    let e = error_of(&r.to_bytes());
    assert!(
        e.starts_with("rec.bin: byte 18: Cannot set VESA mode 0x105 (1024x768)"),
        "{e}"
    );
    let e = error_of(&bytes_of(with(3, Some(mode101()))));
    assert!(e.contains("a second mode set"), "{e}");
    let e = error_of(&bytes_of(sample().events[1..].to_vec()));
    assert!(
        e.contains("byte 18: a black palette (02h) record before the mode set"),
        "{e}"
    );
}

#[test]
fn costs_beyond_a_row_of_the_mode_are_refused() {
    let most = max_row_work(640);
    // Two costs before one row: the first is not followed by its row.
    let two = with(4, Some(Event::Cost(most)));
    let e = error_of(&bytes_of(two.clone()));
    let (first, second) = (offset_of(&two, 4), offset_of(&two, 5));
    assert!(
        e.contains(&format!(
            "byte {second}: the cost record at byte {first} is followed by a cost"
        )),
        "{e}"
    );
    let mut events = sample().events;
    events[4] = Event::Cost(most);
    Recording::parse(&bytes_of(events.clone()), Path::new("r")).unwrap();
    let at = offset_of(&events, 4);
    let mut a = most.to_array();
    for i in 0..Work::FIELDS {
        for v in [a[i] + 1, u64::MAX] {
            let was = a[i];
            a[i] = v;
            events[4] = Event::Cost(Work::from_array(a));
            let e = error_of(&bytes_of(events.clone()));
            assert!(
                e.starts_with(&format!("rec.bin: byte {at}: a cost record of {v} ")),
                "{e}"
            );
            a[i] = was;
        }
    }
    // A cost record must come before a row.
    let e = error_of(&bytes_of(with(5, None)));
    assert!(
        e.contains("is followed by a beep (07h) record, not by its row"),
        "{e}"
    );
}

#[test]
fn the_paced_time_is_bounded_as_documented() {
    let days = |s: f64| s / 86_400.0;
    let years = |s: f64| days(s) / 365.25;
    let dx = max_paced_seconds(&CostModel::I486DX_33, 1280, 1024);
    let sx = max_paced_seconds(&CostModel::I486SX_25, 1280, 1024);
    eprintln!("{} {}", years(dx), years(sx));
    assert!((21.0..23.0).contains(&years(dx)), "{}", years(dx));
    assert!((1400.0..1430.0).contains(&years(sx)), "{}", years(sx));
    // No counter sum of a valid recording overflows.
    let w = max_row_work(1280);
    let mut total = Work::default();
    for _ in 0..1024 {
        total = total.plus(&w);
    }
    assert!(total.to_array().iter().all(|&v| v < u64::MAX / 1024));
}

#[test]
fn rows_stay_on_the_screen_and_the_run_ends_as_ray_ends() {
    let cases: Vec<(Vec<Event>, usize, &str)> = vec![
        (
            with(
                5,
                Some(Event::Call(Call::Row {
                    x: 600,
                    y: 0,
                    bytes: vec![0; 41],
                })),
            ),
            5,
            "a row of 41 pixels at (600, 0) does not fit the 640x480 screen",
        ),
        (with(6, Some(row(480))), 6, "at (0, 480) does not fit"),
        (with(7, Some(Event::Call(Call::Beep))), 7, "a second beep"),
        (
            with(7, Some(Event::Call(Call::WaitKey))),
            10,
            "a third key wait",
        ),
        (
            with(9, Some(Event::Call(Call::ShowPalette))),
            9,
            "a second VESA_ShowPalette",
        ),
        (
            with(11, Some(row(3))),
            11,
            "a row (06h) record after VESA_Close",
        ),
        (with(10, None), 10, "the run ends without VESA_Close"),
    ];
    for (events, index, said) in cases {
        let e = error_of(&bytes_of(events.clone()));
        let at = offset_of(&events, index);
        assert!(e.starts_with(&format!("rec.bin: byte {at}: ")), "{e}");
        assert!(e.contains(said), "{e}");
    }
    let mut events = sample().events;
    for y in 1..480 {
        events.insert(6, row(y));
    }
    Recording::parse(&bytes_of(events.clone()), Path::new("r")).unwrap();
    events.insert(6, row(7));
    let e = error_of(&bytes_of(events.clone()));
    let at = offset_of(&events, 485);
    assert!(
        e.contains(&format!("byte {at}: more rows than the 480 of mode 0x101")),
        "{e}"
    );
    for n in [0, 256, u32::MAX] {
        let mut events = sample().events;
        events[11] = Event::End(n);
        let e = error_of(&bytes_of(events.clone()));
        assert!(e.contains(&format!("`Colors used` is {n}")), "{e}");
    }
    // A huge row count is refused before anything is allocated.
    let mut bytes = bytes_of(sample().events[..5].to_vec());
    bytes.extend_from_slice(&[0x06, 0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF]);
    let e = error_of(&bytes);
    assert!(e.contains("a row of 4294967295 pixels"), "{e}");
}

/// A recording made on the fly, `blocks` times the same palette
/// records between a valid start and end; counts the bytes read.
struct Endless {
    head: Vec<u8>,
    block: Vec<u8>,
    tail: Vec<u8>,
    blocks: u64,
    at: u64,
    read: std::rc::Rc<std::cell::Cell<u64>>,
}

impl Read for Endless {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let body = self.block.len() as u64 * self.blocks;
        let (h, t) = (self.head.len() as u64, self.tail.len() as u64);
        let mut n = 0;
        while n < buf.len() && self.at < h + body + t {
            let a = self.at;
            buf[n] = if a < h {
                self.head[a as usize]
            } else if a < h + body {
                self.block[((a - h) % self.block.len() as u64) as usize]
            } else {
                self.tail[(a - h - body) as usize]
            };
            n += 1;
            self.at += 1;
        }
        self.read.set(self.read.get() + n as u64);
        Ok(n)
    }
}

#[test]
fn a_long_recording_is_read_as_it_is_played() {
    let events = sample().events;
    let head = bytes_of(events[..3].to_vec());
    let mut block = Vec::new();
    for i in 0..=255u8 {
        encode(
            &Event::Call(Call::LoadColor(i, i as i32 & 63, 7, 9)),
            &mut block,
        );
    }
    encode(&Event::Call(Call::Activate), &mut block);
    let mut tail = Vec::new();
    for e in &events[3..] {
        encode(e, &mut tail);
    }
    let read = std::rc::Rc::new(std::cell::Cell::new(0));
    // 64 MiB of palette records.
    let blocks = (64u64 << 20) / block.len() as u64;
    let input = Endless {
        head,
        block,
        tail,
        blocks,
        at: 0,
        read: read.clone(),
    };
    let buffer = 1 << 16;
    let mut reader =
        RecordReader::new(BufReader::with_capacity(buffer, input), Path::new("x")).unwrap();
    let mut svga = RaySvga::new(reader.card());
    let mut records = 0u64;
    let mut most_ahead = 0;
    let colors = replay(
        &mut reader,
        &mut svga,
        |_, _| {},
        |_| {
            records += 1;
            most_ahead = most_ahead.max(read.get().saturating_sub(records * 14));
            false
        },
    )
    .unwrap();
    assert_eq!(colors, Some(255));
    assert!(records > 4_000_000, "{records}");
    // Never more than the buffer read ahead of what was played (each
    // record played is at most 14 bytes here, the first few aside).
    assert!(most_ahead <= buffer as u64 + 64, "{most_ahead}");
    assert_eq!(svga.memory_palette[255], [63, 7, 9]);
}

#[test]
fn a_run_of_activations_is_made_once_with_the_same_result() {
    let mut events = sample().events;
    let mut more = vec![Event::Call(Call::Activate); 5];
    more.extend([
        Event::Call(Call::LoadColor(3, 1, 2, 3)),
        Event::Call(Call::Activate),
        Event::Call(Call::Activate),
    ]);
    events.splice(3..3, more);
    let bytes = bytes_of(events.clone());
    let mut reader = RecordReader::new(&bytes[..], Path::new("r")).unwrap();
    let mut streamed = RaySvga::new(reader.card());
    replay(&mut reader, &mut streamed, |_, _| {}, |_| false).unwrap();
    // Every call made, as RAY made them.
    let mut each = RaySvga::new(CardConfig::default());
    for e in &events {
        if let Event::Call(call) = e {
            call.apply(&mut each).unwrap();
        }
    }
    assert_eq!(streamed.capture(), each.capture());
    assert_eq!(streamed.machine().card.dac, each.machine().card.dac);
    assert_eq!(streamed.machine().memory, each.machine().memory);
    assert_eq!(streamed.machine().card.vram, each.machine().card.vram);
    assert_eq!(streamed.memory_palette, each.memory_palette);
}

/// The sample up to its first row, then a speed change, a second row and
/// the cut-short record.
fn cut_sample() -> Vec<Event> {
    let mut events = sample().events[..6].to_vec();
    events.extend([Event::Speed(Speed::Sx25), row(1), Event::Cut]);
    events
}

#[test]
fn a_cut_recording_replays_to_its_last_row_and_says_so() {
    let events = cut_sample();
    let bytes = bytes_of(events.clone());
    let r = Recording::parse(&bytes, Path::new("cut")).unwrap();
    assert_eq!(r.events, events);
    assert_eq!(r.colors_used(), None);
    let mut reader = RecordReader::new(&bytes[..], Path::new("cut")).unwrap();
    let mut svga = RaySvga::new(reader.card());
    let mut speeds = Vec::new();
    let colors = replay(
        &mut reader,
        &mut svga,
        |_, aside| {
            if let Aside::Speed(s) = aside {
                speeds.push(s);
            }
        },
        |_| false,
    )
    .unwrap();
    assert_eq!(colors, None);
    assert!(reader.cut_short());
    assert_eq!(speeds, [Speed::Sx25]);
    // The second row is on the card.
    assert_eq!(svga.machine().card.vram[640 + 5], 6);
    let s = RecordReader::new(&bytes[..], Path::new("cut"))
        .unwrap()
        .summarize()
        .unwrap();
    assert!(s.cut_short);
    assert_eq!((s.traced_rows, s.colors_used), (2, 0));
    // Nothing may follow the cut-short record, and a bad speed is refused.
    let mut more = bytes.clone();
    more.push(0x07);
    assert!(error_of(&more).contains("data after the end record"));
    let mut bad = bytes_of(sample().events[..6].to_vec());
    bad.extend_from_slice(&[0x0C, 9, 0, 0, 0, 0, 0, 0, 0, 0]);
    assert!(
        error_of(&bad).contains("speed record of kind 9"),
        "{}",
        error_of(&bad)
    );
}

#[test]
fn a_recorder_stopped_by_quit_keeps_the_run_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.rec");
    let file = PendingFile::create(&path).unwrap();
    let (speeds, quit) = (SpeedSlot::default(), Rc::new(Cell::new(false)));
    let mut rec = Recorder::new(
        RaySvga::new(CardConfig::default()),
        Some(file),
        CardConfig::default(),
    )
    .with_keys(speeds.clone(), quit.clone());
    rec.set_mode(0x101, 640, 480).unwrap();
    rec.write_pixel(0, 0, &[1; 640]);
    speeds.set(Some(Speed::Times(4.0)));
    rec.write_pixel(0, 1, &[2; 640]);
    quit.set(true);
    // What the run does after the quit is not recorded.
    rec.write_pixel(0, 2, &[0; 640]);
    assert!(!path.exists(), "nothing is in place before the end");
    assert!(rec.cut_short().unwrap());
    let r = Recording::load(&path).unwrap();
    assert_eq!(r.traced_rows(), 2);
    assert_eq!(r.events.last(), Some(&Event::Cut));
    assert!(r.events.contains(&Event::Speed(Speed::Times(4.0))));
}
