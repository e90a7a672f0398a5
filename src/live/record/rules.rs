//! The rules a recording keeps, checked record by record as it is read.

use super::*;

/// Why a record breaks the rules (see the module documentation).
pub(super) enum Broken {
    /// Said in words.
    What(String),
    /// The card cannot set the mode.
    SetMode(SetModeError),
}

impl From<String> for Broken {
    fn from(s: String) -> Broken {
        Broken::What(s)
    }
}

/// The mode a recording sets, and where.
#[derive(Debug, Clone, Copy)]
pub(super) struct ModeSet {
    pub(super) mode: u16,
    pub(super) width: u16,
    pub(super) height: u16,
    at: u64,
}

/// The rules a recording of a run of RAY follows, and how far it is.
#[derive(Debug)]
pub(super) struct Rules {
    card: CardConfig,
    mode: Option<ModeSet>,
    rows: u32,
    cost_at: Option<u64>,
    beeps: u32,
    waits: u32,
    palette_shown: bool,
    closed_at: Option<u64>,
}

impl Rules {
    pub(super) fn new(card: CardConfig) -> Rules {
        Rules {
            card,
            mode: None,
            rows: 0,
            cost_at: None,
            beeps: 0,
            waits: 0,
            palette_shown: false,
            closed_at: None,
        }
    }

    /// Checks that a record with `tag` may come next, and counts it.
    pub(super) fn next(&mut self, tag: u8) -> Result<(), String> {
        let name = record_name(tag);
        if let Some(at) = self.cost_at.take() {
            if tag != 0x06 {
                return Err(format!(
                    "the cost record at byte {at} is followed by a {name} record, not by its row"
                ));
            }
        }
        if tag == 0x0D {
            // A run may be cut short anywhere.
            return Ok(());
        }
        if let Some(m) = self.mode {
            if tag == 0x01 {
                return Err(format!(
                    "a second mode set (the recording sets its mode at byte {}; RAY sets one)",
                    m.at
                ));
            }
        } else if tag != 0x01 {
            return Err(format!(
                "a {name} record before the mode set: a recording begins with VESA_SetMode"
            ));
        }
        if let Some(at) = self.closed_at {
            if tag != 0xFF {
                return Err(format!(
                    "a {name} record after VESA_Close (byte {at}): only the end record may follow it"
                ));
            }
        }
        match tag {
            0x07 => {
                self.beeps += 1;
                if self.beeps > 1 {
                    return Err("a second beep (RAY beeps once)".into());
                }
            }
            0x08 => {
                self.waits += 1;
                if self.waits > 2 {
                    return Err("a third key wait (RAY waits for a key twice at most)".into());
                }
            }
            0x09 => {
                if self.palette_shown {
                    return Err("a second VESA_ShowPalette (RAY shows the palette once)".into());
                }
                self.palette_shown = true;
            }
            0xFF if self.closed_at.is_none() => {
                return Err("the run ends without VESA_Close".into());
            }
            _ => {}
        }
        Ok(())
    }

    pub(super) fn mode(&self) -> ModeSet {
        // `next` lets nothing but a mode set through before the mode.
        self.mode.unwrap_or(ModeSet {
            mode: 0,
            width: 0,
            height: 0,
            at: 0,
        })
    }

    pub(super) fn set_mode(
        &mut self,
        at: u64,
        mode: u16,
        width: u16,
        height: u16,
    ) -> Result<(), Broken> {
        if width == 0 || height == 0 {
            return Err(
                format!("a mode set of zero size ({width}x{height}) for mode {mode:#x}").into(),
            );
        }
        let Some(known) = VesaMode::find(mode) else {
            return Err(format!("mode {mode:#x} is not a VESA mode (100h-107h)").into());
        };
        if (known.width, known.height) != (width, height) {
            return Err(format!(
                "a mode set of {width}x{height} for mode {mode:#x}, which is {}x{}",
                known.width, known.height
            )
            .into());
        }
        // The card the recording names, as RAY would find it.
        RaySvga::new(self.card)
            .set_mode(mode, width, height)
            .map_err(Broken::SetMode)?;
        self.mode = Some(ModeSet {
            mode,
            width,
            height,
            at,
        });
        Ok(())
    }

    /// Checks a row's place before its bytes are read.
    pub(super) fn row(&mut self, x: u16, y: u16, count: u32) -> Result<(), String> {
        let m = self.mode();
        if u64::from(x) + u64::from(count) > u64::from(m.width) || y >= m.height {
            return Err(format!(
                "a row of {count} pixels at ({x}, {y}) does not fit the {}x{} screen of mode {:#x}",
                m.width, m.height, m.mode
            ));
        }
        self.rows += 1;
        if self.rows > u32::from(m.height) {
            return Err(format!(
                "more rows than the {} of mode {:#x} (RAY writes each row once)",
                m.height, m.mode
            ));
        }
        Ok(())
    }

    pub(super) fn cost(&mut self, at: u64, w: &Work) -> Result<(), String> {
        let m = self.mode();
        let max = max_row_work(m.width).to_array();
        for ((v, limit), name) in w.to_array().into_iter().zip(max).zip(COUNTERS) {
            if v > limit {
                return Err(format!(
                    "a cost record of {v} {name}; a row of mode {:#x} ({} pixels) counts at most {limit}",
                    m.mode, m.width
                ));
            }
        }
        self.cost_at = Some(at);
        Ok(())
    }

    pub(super) fn close(&mut self, at: u64) {
        self.closed_at = Some(at);
    }
}
