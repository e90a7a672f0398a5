//! `vesaray inspect`: the story of one pixel.

use clap::Args;

use super::args::{CardArgs, Failure, SceneArgs};
use super::progress::Progress;
use super::stdout::print;
use vesaray::scene::quote::quote;
use vesaray::study::inspect::{on_screen, Run, RunPath, TestList};

#[derive(Args, Debug)]
#[command(
    override_usage = "vesaray inspect [OPTIONS] [SCENE] <X> <Y> [<X> <Y>]...",
    // The arguments as the usage line gives them: clap lists the
    // hidden words below as `[X Y]...` (they are parsed as words after
    // an optional SCENE, then sorted out by `run`).
    help_template = "{about-with-newline}\n{usage-heading} {usage}\n\n\
        Arguments:\n{positionals}\n  <X>      Screen column (origin at the left, as in video memory)\n  \
        <Y>      Screen row (origin at the top; row Y is world height Z = GetMaxY - Y)\n           \
        Several X Y pairs inspect several pixels of the same run\n\n\
        Options:\n{options}{after-help}"
)]
pub struct InspectArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// X and Y pairs: screen column and row (origin top-left, as in video
    /// memory; row Y is world height Z = GetMaxY - Y).
    #[arg(value_name = "X Y", num_args = 0.., hide = true)]
    coords: Vec<String>,
    /// Print JSON instead of text: one object for one pixel, an array of
    /// them for several (every intersection test is in it).
    #[arg(long)]
    json: bool,
    /// List every intersection test in the text, misses included (by
    /// default: the tests that hit, and a count of the misses).
    #[arg(long)]
    all: bool,
    /// Run the scene on the plain port (one thread) instead of the
    /// byte-identical fast path before inspecting.
    #[arg(long)]
    plain: bool,
    #[command(flatten)]
    card: CardArgs,
}

/// Runs `vesaray inspect`.
pub fn run(args: &InspectArgs) -> Result<(), Failure> {
    // `[SCENE] X Y [X Y]...`: clap fills the optional SCENE first, so
    // with an even number of words SCENE holds the first X.
    let mut words: Vec<String> = args
        .scene
        .scene
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    words.extend(args.coords.iter().cloned());
    let mut scene_args = args.scene.clone();
    let is_number = |w: &String| w.trim().parse::<i64>().is_ok();
    let pairs = if words.len().is_multiple_of(2) {
        if let Some(first) = words.first().filter(|w| !is_number(w)) {
            if words[1..].iter().all(is_number) {
                return Err(Failure::usage(format!(
                    "the pixels come in X Y pairs: `{}` is followed by {} numbers",
                    quote(first),
                    words.len() - 1
                )));
            }
        }
        scene_args.scene = None;
        &words[..]
    } else if words.iter().all(is_number) {
        // `inspect 1 2 3`: numbers only, so no scene file; one is unpaired.
        return Err(Failure::usage(format!(
            "the pixels come in X Y pairs, but {} numbers were given",
            words.len()
        )));
    } else {
        &words[1..]
    };
    if pairs.is_empty() {
        return Err(Failure::usage(
            "inspect needs the pixel: vesaray inspect [SCENE] X Y [X Y]...",
        ));
    }
    let coord = |name: &str, s: &str| {
        s.trim()
            .parse::<i64>()
            .map_err(|_| Failure::input(format!("{name} must be an integer, not `{}`", quote(s))))
    };
    let pixels = pairs
        .chunks(2)
        .map(|p| Ok((coord("X", &p[0])?, coord("Y", &p[1])?)))
        .collect::<Result<Vec<_>, Failure>>()?;
    let scene = scene_args.load()?;
    let card = args.card.config()?;
    scene_args.check_card(&scene, &card)?;
    let (width, height) = scene.render.resolution();
    for &(x, y) in &pixels {
        on_screen(x, y, width, height)?;
    }
    let path = if args.plain {
        RunPath::Plain
    } else {
        RunPath::Fast
    };
    let mut progress = Progress::new("inspect: the run", height.into(), "rows");
    let run = Run::traced(&scene, card, path, &mut |n| progress.set(n.into()));
    progress.finish();
    let run = run?;
    // Each pixel is inspected, written and dropped in turn: the memory
    // stays flat in the number of pixels.
    let list = if args.all {
        TestList::All
    } else {
        TestList::Hits
    };
    if args.json && pixels.len() != 1 {
        // As `serde_json::to_string_pretty` writes the list, an item at a
        // time: each item's own lines indented by two spaces.
        if pixels.is_empty() {
            return print("[]\n");
        }
        print("[\n")?;
        for (k, &(x, y)) in pixels.iter().enumerate() {
            let text = serde_json::to_string_pretty(&run.inspect(x, y)?).map_err(Failure::io)?;
            let mut chunk = String::with_capacity(text.len() + text.len() / 8 + 4);
            if k > 0 {
                chunk.push_str(",\n");
            }
            for (i, line) in text.lines().enumerate() {
                if i > 0 {
                    chunk.push('\n');
                }
                chunk.push_str("  ");
                chunk.push_str(line);
            }
            print(&chunk)?;
        }
        return print("\n]\n");
    }
    for (k, &(x, y)) in pixels.iter().enumerate() {
        let inspection = run.inspect(x, y)?;
        let text = if args.json {
            let mut t = serde_json::to_string_pretty(&inspection).map_err(Failure::io)?;
            t.push('\n');
            t
        } else if k > 0 {
            format!("\n{}", inspection.to_text(&run.world, list))
        } else {
            inspection.to_text(&run.world, list)
        };
        print(&text)?;
    }
    Ok(())
}
