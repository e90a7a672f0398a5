//! What every case must satisfy, and the tally of cases by category with
//! the failures kept for reproduction.
//!
//! The contract (issue 11 and the project rules): never panic; bad input
//! is exit status 2 with a one-line message that names the file (and,
//! for scenes, the line and column; for recordings, the byte offset),
//! quotes nothing raw (no control characters) and stays short; nothing
//! is written for a failed run (no output, no temporary file); memory
//! stays bounded.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::child::Outcome;

/// The longest acceptable error message, past the file name.
pub const MESSAGE_LIMIT: usize = 240;

/// `s` cut to `n` characters, with an ellipsis.
pub fn clip(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        format!("{}...", s.chars().take(n).collect::<String>())
    }
}

/// The message is one line, free of control characters, and at most
/// [`MESSAGE_LIMIT`] characters past `file`.
pub fn one_short_line(msg: &str, file: &str) -> Result<(), String> {
    if let Some(c) = msg.chars().find(|c| c.is_control()) {
        return Err(format!(
            "message holds control character {c:?}: {:?}",
            clip(msg, 200)
        ));
    }
    let len = msg.chars().count();
    if len > file.chars().count() + MESSAGE_LIMIT {
        return Err(format!(
            "message is {len} characters long: {:?}",
            clip(msg, 200)
        ));
    }
    Ok(())
}

/// A scene error message: `FILE:LINE:COLUMN: what`, with LINE and COLUMN
/// inside the text (`src_lines` lines), on one short line.
pub fn scene_message(msg: &str, file: &str, src_lines: usize) -> Result<(), String> {
    one_short_line(msg, file)?;
    let rest = msg
        .strip_prefix(file)
        .and_then(|r| r.strip_prefix(':'))
        .ok_or_else(|| {
            format!(
                "message does not start with `{file}:`: {:?}",
                clip(msg, 200)
            )
        })?;
    let mut parts = rest.splitn(3, ':');
    let num = |p: Option<&str>| p.and_then(|s| s.parse::<usize>().ok()).filter(|&n| n >= 1);
    match (num(parts.next()), num(parts.next()), parts.next()) {
        (Some(line), Some(_col), Some(what)) if what.starts_with(' ') && what.len() > 1 => {
            if line > src_lines + 1 {
                return Err(format!(
                    "line {line} past the end of a {src_lines}-line file: {msg:?}"
                ));
            }
            Ok(())
        }
        _ => Err(format!(
            "message does not name line and column: {:?}",
            clip(msg, 200)
        )),
    }
}

/// Says whether `msg` names a byte offset (`byte N` or `offset N`).
pub fn names_offset(msg: &str) -> bool {
    ["byte ", "offset "].iter().any(|w| {
        msg.match_indices(w)
            .any(|(i, _)| msg[i + w.len()..].starts_with(|c: char| c.is_ascii_digit()))
    })
}

/// The files in `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// What a run of the binary on `input` may do.
pub struct Expect<'a> {
    /// The input file, which an error must name.
    pub input: &'a Path,
    /// The directory the outputs go to (the child's working directory).
    pub out_dir: &'a Path,
    /// The outputs a successful run writes, by file name.
    pub outputs: &'a [&'a str],
    /// The input must be refused (exit 2).
    pub must_reject: bool,
    /// The input must be accepted (exit 0).
    pub must_accept: bool,
    /// An error must name a byte offset.
    pub needs_offset: bool,
    /// Peak resident memory allowed, in bytes.
    pub max_rss: u64,
}

/// Checks a run of the binary against the contract.
pub fn check_run(o: &Outcome, e: &Expect) -> Result<(), String> {
    let fail = |what: String| Err(format!("{what} [{}]", o.describe()));
    if o.timed_out {
        return fail("did not finish in time".into());
    }
    if o.code == Some(101) || o.stderr.contains("panicked") {
        return fail("panicked".into());
    }
    if let Some(sig) = o.signal {
        return fail(format!("killed by signal {sig}"));
    }
    if o.max_rss > e.max_rss {
        return fail(format!(
            "peak memory {} MiB over the bound of {} MiB",
            o.max_rss >> 20,
            e.max_rss >> 20
        ));
    }
    let left = listing(e.out_dir);
    match o.code {
        Some(0) => {
            if e.must_reject {
                return fail("accepted input that must be refused (exit 0)".into());
            }
            let mut want: Vec<String> = e.outputs.iter().map(|s| s.to_string()).collect();
            want.sort();
            if left != want {
                return fail(format!("a successful run left {left:?}, not {want:?}"));
            }
            Ok(())
        }
        Some(2) => {
            if e.must_accept {
                return fail("refused a valid input".into());
            }
            if !left.is_empty() {
                return fail(format!(
                    "a failed run left {left:?} in the output directory"
                ));
            }
            let file = e.input.display().to_string();
            let msg = o.stderr.strip_suffix('\n').unwrap_or(&o.stderr);
            if msg.contains('\n') {
                return fail("the error is more than one line".into());
            }
            if !msg.contains(&file) {
                return fail("the error does not name the input file".into());
            }
            one_short_line(msg, &format!("vesaray: {file}"))?;
            if e.needs_offset && !names_offset(msg) {
                return fail("the error names no byte offset".into());
            }
            Ok(())
        }
        other => fail(format!(
            "exit status {other:?}, expected 0 or 2 (2 for bad input)"
        )),
    }
}

/// One failed case.
struct Failed {
    case: usize,
    what: String,
    reason: String,
    saved: PathBuf,
}

/// Cases tried and handled cleanly per category, and the failures.
pub struct Tally {
    name: &'static str,
    seed: u64,
    rows: BTreeMap<&'static str, (usize, usize)>,
    order: Vec<&'static str>,
    failures: BTreeMap<&'static str, Vec<Failed>>,
    start: std::time::Instant,
}

/// Failures kept per category (the rest are only counted).
const KEEP: usize = 3;

impl Tally {
    /// An empty tally for test `name` run with `seed`; `categories` fixes
    /// the table's order.
    pub fn new(name: &'static str, seed: u64, categories: &[&'static str]) -> Tally {
        Tally {
            name,
            seed,
            rows: categories.iter().map(|c| (*c, (0, 0))).collect(),
            order: categories.to_vec(),
            failures: BTreeMap::new(),
            start: std::time::Instant::now(),
        }
    }

    /// Records case `case` of `category` (input `bytes`, saved with
    /// extension `ext` if it failed).
    pub fn record(
        &mut self,
        category: &'static str,
        case: usize,
        what: &str,
        bytes: &[u8],
        ext: &str,
        result: Result<(), String>,
    ) {
        if !self.order.contains(&category) {
            self.order.push(category);
        }
        let row = self.rows.entry(category).or_default();
        row.0 += 1;
        match result {
            Ok(()) => row.1 += 1,
            Err(reason) => {
                let kept = self.failures.entry(category).or_default();
                if kept.len() < KEEP {
                    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
                    std::fs::create_dir_all(&dir).expect("failure directory");
                    let slug: String = category
                        .chars()
                        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
                        .collect();
                    let saved = dir.join(format!(
                        "{}-seed{}-case{case}-{slug}.{ext}",
                        self.name, self.seed
                    ));
                    std::fs::write(&saved, bytes).expect("saving a failing case");
                    kept.push(Failed {
                        case,
                        what: what.to_string(),
                        reason,
                        saved,
                    });
                } else {
                    kept.push(Failed {
                        case,
                        what: String::new(),
                        reason,
                        saved: PathBuf::new(),
                    });
                }
            }
        }
    }

    /// The table: category, cases tried, handled cleanly.
    pub fn table(&self) -> String {
        let mut s = format!("{:<40} {:>6} {:>8}\n", "category", "tried", "clean");
        let (mut t, mut c) = (0, 0);
        for cat in &self.order {
            let (tried, clean) = self.rows[cat];
            s += &format!("{cat:<40} {tried:>6} {clean:>8}\n");
            t += tried;
            c += clean;
        }
        s += &format!("{:<40} {t:>6} {c:>8}\n", "total");
        s
    }

    /// Prints the table and panics with the kept failures if any case
    /// failed.
    pub fn finish(self) {
        let table = self.table();
        println!(
            "{} (seed {}, {:.1} s):\n{table}",
            self.name,
            self.seed,
            self.start.elapsed().as_secs_f64()
        );
        if self.failures.is_empty() {
            return;
        }
        let mut s = format!(
            "{}: cases failed (seed {}; set VESARAY_FUZZ_SEED={} to reproduce)\n{table}",
            self.name, self.seed, self.seed
        );
        for cat in &self.order {
            let Some(fs) = self.failures.get(cat) else {
                continue;
            };
            s += &format!("\n{cat}: {} failed\n", fs.len());
            let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
            for f in fs {
                let key = f
                    .reason
                    .split([' ', ':', '(', '[', ')'])
                    .filter(|w| !w.is_empty())
                    .take(4)
                    .map(|w| {
                        if w.starts_with(|c: char| c.is_ascii_digit()) {
                            "N"
                        } else {
                            w
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(" ");
                *reasons.entry(key).or_default() += 1;
            }
            for (key, n) in reasons {
                s += &format!("  {n} x {key}\n");
            }
            for f in fs.iter().filter(|f| !f.saved.as_os_str().is_empty()) {
                s += &format!(
                    "  case {} ({}): {}\n    bytes: {}\n",
                    f.case,
                    clip(&f.what, 120),
                    clip(&f.reason, 400),
                    f.saved.display()
                );
            }
        }
        panic!("{s}");
    }
}
