//! The floor of a `vesaray render --features none --tga FILE` run: a Rust
//! program that writes the same TGA file and nothing else.
//!
//! Without `#define Diffuse` every pixel of Figure 1 is the ambient colour
//! (40, 40, 40), so the file is an 18-byte header (type 2, 640x480, 24
//! bits, top-left origin) and 921,600 bytes of `0x28`: 921,618 bytes. They
//! are written as `vesaray` commits a file: into a temporary file next to
//! the destination, which is then swapped with an existing destination
//! (`renameat2(RENAME_EXCHANGE)`, the old file removed) or renamed to a
//! new one. No fsync, as in `vesaray`.
//!
//! Build it with `cargo build --release --example tga_floor`, then compare
//! the two whole processes, interleaved:
//!
//! ```text
//! tools/whole_process.py --rounds 41 \
//!     floor='target/release/examples/tga_floor /tmp/floor.tga' \
//!     none='target/release/vesaray render --features none --tga /tmp/none.tga'
//! ```
//!
//! Arguments: `OUT [WIDTH HEIGHT [B G R]]` (default `640 480 40 40 40`).

use std::io::{self, Write};
use std::path::Path;
use std::process::ExitCode;

use vesaray::run::output::swap_names;

/// The TGA file of a `width` x `height` picture of one colour (`bgr`).
fn uniform_tga(width: u16, height: u16, bgr: [u8; 3]) -> Vec<u8> {
    let pixels = usize::from(width) * usize::from(height);
    let mut file = Vec::with_capacity(18 + 3 * pixels);
    file.extend_from_slice(&[0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    file.extend_from_slice(&width.to_le_bytes());
    file.extend_from_slice(&height.to_le_bytes());
    file.extend_from_slice(&[24, 0x20]);
    if bgr[0] == bgr[1] && bgr[1] == bgr[2] {
        file.resize(18 + 3 * pixels, bgr[0]);
    } else {
        for _ in 0..pixels {
            file.extend_from_slice(&bgr);
        }
    }
    file
}

/// Writes `bytes` to `out` all or nothing.
fn commit(out: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut temp = tempfile::Builder::new()
        .prefix(".tga-floor-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    temp.write_all(bytes)?;
    // The mode `vesaray` gives its files (tempfile makes them 0600).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        temp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    let temp = temp.into_temp_path();
    if out.exists() && swap_names(&temp, out).is_ok() {
        // The old file is under the temporary name now.
        return temp.close();
    }
    temp.persist(out).map_err(|e| e.error)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: u16| -> Result<u16, String> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse()
                .map_err(|_| format!("argument {}: `{s}` is not a number", i + 1))
        })
    };
    let parsed = (|| -> Result<_, String> {
        let out = args
            .first()
            .ok_or("usage: tga_floor OUT [WIDTH HEIGHT [B G R]]")?;
        let (w, h) = (number(1, 640)?, number(2, 480)?);
        let byte = |i| -> Result<u8, String> {
            u8::try_from(number(i, 40)?).map_err(|_| format!("argument {}: not a byte", i + 1))
        };
        Ok((out.clone(), w, h, [byte(3)?, byte(4)?, byte(5)?]))
    })();
    let (out, w, h, bgr) = match parsed {
        Ok(p) => p,
        Err(e) => {
            eprintln!("tga_floor: {e}");
            return ExitCode::from(2);
        }
    };
    match commit(Path::new(&out), &uniform_tga(w, h, bgr)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tga_floor: {out}: {e}");
            ExitCode::from(1)
        }
    }
}
