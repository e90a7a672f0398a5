//! `vesaray estimate`: how long RAY took on a 486, without a display.
//!
//! The work of the whole picture is measured as `play`'s title bar does
//! ([`picture_work`]) and weighted by each CPU model of the cost model
//! ([`CostModel::seconds`]).

use clap::Args;
use vesaray::scene::quote::quote_path;

use super::args::{Failure, SceneArgs};
use super::stdout::print_line;
use vesaray::live::cost::{picture_work, Clock, CostModel, Work};

/// The CPU models an estimate is given for, in the order printed.
pub const MODELS: [&CostModel; 2] = [&CostModel::I486DX_33, &CostModel::I486SX_25];

#[derive(Args, Debug)]
pub struct EstimateArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Print one JSON document (the work counted, and per CPU model the
    /// seconds) instead of text.
    #[arg(long)]
    json: bool,
}

/// The estimate per CPU model of `work`, as JSON: an array of
/// `{"cpu", "seconds", "clock"}` (`clock` as `m:ss`).
pub fn estimates_json(work: &Work) -> serde_json::Value {
    MODELS
        .iter()
        .map(|m| {
            let seconds = m.seconds(work);
            serde_json::json!({
                "cpu": m.name,
                "seconds": seconds,
                "clock": Clock(seconds).to_string(),
            })
        })
        .collect()
}

/// `work`'s counts as a JSON object, one key per [`Work`] field.
fn work_json(w: &Work) -> serde_json::Value {
    serde_json::json!({
        "pixels": w.pixels,
        "add": w.add,
        "mul": w.mul,
        "div": w.div,
        "sqrt": w.sqrt,
        "pow": w.pow,
        "cmp": w.cmp,
        "neg": w.neg,
        "to_int": w.to_int,
        "from_int": w.from_int,
        "palette_cells": w.palette_cells,
        "palette_loads": w.palette_loads,
        "activations": w.activations,
        "vram_bytes": w.vram_bytes,
    })
}

/// Runs `vesaray estimate`.
pub fn run(args: &EstimateArgs) -> Result<(), Failure> {
    let scene = args.scene.load()?;
    let Some(mode) = scene.render.vesa_mode() else {
        return Err(Failure::input(format!(
            "mode {:#x} is not a 256-colour VESA mode",
            scene.render.mode
        )));
    };
    let name = match &args.scene.scene {
        Some(p) => quote_path(p),
        None => "Figure 1".to_string(),
    };
    let work = picture_work(&scene);
    if args.json {
        let doc = serde_json::json!({
            "scene": name,
            "mode": format!("{:#x}", mode.number),
            "width": mode.width,
            "height": mode.height,
            "work": work_json(&work),
            "estimates": estimates_json(&work),
        });
        let text = serde_json::to_string_pretty(&doc).map_err(Failure::io)?;
        return print_line(&text);
    }
    let mut text = format!(
        "{name}, mode {:#x} ({}x{}): RAY's run as the cost model estimates it\n",
        mode.number, mode.width, mode.height
    );
    for m in MODELS {
        let seconds = m.seconds(&work);
        text.push_str(&format!(
            "{:<10} {:>8}  ({seconds:.1} s)\n",
            m.name,
            Clock(seconds).to_string()
        ));
    }
    super::stdout::print(&text)
}
