//! A VESA VBE 1.2 Super VGA card and its BIOS, at the level a DOS program
//! sees them: INT 10h calls with registers, a 64 KiB window at A000h over
//! banked video memory, a 6-bit DAC behind ports 3C6h-3C9h.
//!
//! - [`modes`]: the eight standard modes 100h-107h and their values.
//! - [`info`]: the VbeInfoBlock and ModeInfoBlock byte layouts.
//! - [`card`]: the hardware state (video memory, windows, registers, DAC,
//!   mode, logical line, display start).
//! - [`sequencer`], [`graphics`], [`attribute`]: the VGA registers of the
//!   planar write/read path and the 16-colour palette.
//! - [`dac`]: the DAC registers and ports.
//! - [`probe`]: what a program learns from 4F00h and 4F01h.
//! - [`bios`]: INT 10h and the VBE functions, on a [`Machine`] with
//!   real-mode memory for ES:DI buffers.

pub mod attribute;
pub mod bios;
pub mod card;
pub mod dac;
pub mod graphics;
pub mod info;
pub mod modes;
pub mod probe;
pub mod sequencer;

pub use bios::{Machine, Regs, VBE_FAILED, VBE_OK};
pub use card::{Card, CardConfig, ConfigError, DisplayError, VideoMode};
pub use dac::Dac;
pub use info::{ModeInfo, VbeInfo};
pub use modes::{MemoryModel, VesaMode, MODES};
pub mod raysvga;
pub use raysvga::{Capture, RayScreen, RaySvga, SetModeError};
