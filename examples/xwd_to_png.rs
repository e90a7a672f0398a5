//! Converts an X Window Dump (`xwd -id WINDOW > shot.xwd`) to PNG: how the
//! README's screenshot of the window was made under Xvfb.
//!
//! `cargo run --example xwd_to_png -- shot.xwd shot.png`

#[path = "../tests/xwd/mod.rs"]
mod xwd;

use std::process::ExitCode;

use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: xwd_to_png IN.xwd OUT.png");
        return ExitCode::from(2);
    };
    let result = std::fs::read(input)
        .map_err(|e| format!("{input}: {e}"))
        .and_then(|bytes| xwd::parse(&bytes).map_err(|e| format!("{input}: {e}")))
        .and_then(|dump| {
            let rgb = dump.crop_rgb(0, 0, dump.width, dump.height);
            let file = vesaray::run::output::PendingFile::create(output.as_ref())
                .map_err(|e| e.to_string())?;
            let mut file = file;
            PngEncoder::new(&mut file)
                .write_image(
                    &rgb,
                    dump.width as u32,
                    dump.height as u32,
                    ExtendedColorType::Rgb8,
                )
                .map_err(|e| format!("{output}: {e}"))?;
            file.commit().map_err(|e| e.to_string())
        });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xwd_to_png: {e}");
            ExitCode::from(1)
        }
    }
}
