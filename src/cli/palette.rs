//! `vesaray palette`: the associative palette against modern quantisers.

use std::path::{Path, PathBuf};
use vesaray::scene::quote::quote_path;

use clap::Args;

use super::args::{parse_byte_list, Failure, SceneArgs};
use super::progress::Progress;
use super::stdout::Report;
use vesaray::run::render::write_png;
use vesaray::study::quantize::sheet::sheet;
use vesaray::study::quantize::study::{self, Sweep};

#[derive(Args, Debug)]
pub struct PaletteArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Print one JSON document instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the contact sheet (PNG): the true-colour picture, RAY's own
    /// run, the best associative row, NeuQuant, Wu and the 6x6x6 cube.
    #[arg(long, value_name = "FILE")]
    sheet: Option<PathBuf>,
    /// Spread values of the sweep, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "0,3,7,15")]
    spreads: String,
    /// Search values of the sweep, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "1,3,7")]
    searches: String,
    /// Table sizes A of the sweep, comma-separated (1 to 255).
    #[arg(long, value_name = "LIST", default_value = "31,63")]
    sizes: String,
    /// Visibility thresholds A0 of the sweep, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "0,10")]
    visibilities: String,
}

/// Runs `vesaray palette`.
pub fn run(args: &PaletteArgs) -> Result<(), Failure> {
    let scene = args.scene.load()?;
    let list = |option: &str, text: &str| {
        parse_byte_list(text)
            .map(|l| l.0)
            .map_err(|e| Failure::usage(format!("{option}: {e}")))
    };
    let (spreads, searches) = (
        list("--spreads", &args.spreads)?,
        list("--searches", &args.searches)?,
    );
    let sizes = list("--sizes", &args.sizes)?;
    let visibilities = list("--visibilities", &args.visibilities)?;
    if let Some(&a) = sizes.iter().find(|&&a| a == 0) {
        return Err(Failure::usage(format!(
            "--sizes: A must be 1 to 255, not {a}"
        )));
    }
    let sweep = Sweep {
        spreads: spreads.iter().map(|&v| v as i32).collect(),
        searches: searches.iter().map(|&v| v as i32).collect(),
        sizes: sizes.iter().map(|&v| v as usize).collect(),
        visibilities: visibilities.iter().map(|&v| v as usize).collect(),
    };
    // Open the sheet first: an unwritable path fails before the work.
    let mut plan = args.scene.plan();
    if let Some(path) = &args.sheet {
        plan.output("--sheet", path);
    }
    let sheet_file = plan.open()?.take("--sheet");
    let mut progress = Progress::new("palette", study::steps(&scene, &sweep) as u64, "steps");
    let study = study::run_observed(&scene, &sweep, &mut |done, _| progress.set(done as u64));
    progress.finish();
    let (result, pictures) = study.map_err(Failure::input)?;
    if let Some(file) = sheet_file {
        let (rgb, w, h) = sheet(&pictures).map_err(Failure::io)?;
        write_png(file, &rgb, w as u32, h as u32).map_err(Failure::io)?;
    }
    let mut text = if args.json {
        let mut t = serde_json::to_string_pretty(&result).map_err(Failure::io)?;
        t.push('\n');
        t
    } else {
        result.to_text()
    };
    if let (Some(path), false) = (&args.sheet, args.json) {
        let names: Vec<String> = vesaray::study::quantize::sheet::tiles(&pictures)
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        text.push_str(&format!(
            "\ncontact sheet {} (left to right, top to bottom): {}\n",
            quote_path(Path::new(path)),
            names.join("; ")
        ));
    }
    Report::new(args.sheet.as_deref()).print(&text)
}
