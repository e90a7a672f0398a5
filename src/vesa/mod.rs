//! Holds: the PC only (machine, BIOS, card components, info blocks, BIOS scripts, the monitor [`screen`]).
//! May use: nothing above it, except [`crate::ray::Capture`] that [`screen`] shows.
//!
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
//! - [`banked`]: window A moved with 4F05h as a program moves it, for
//!   the writes and reads of RAYSVGA and the test card.
//! - [`machine`]: the [`Machine`]: real-mode memory and ROM, the card,
//!   the port dispatch.
//! - [`bios`]: INT 10h and the VBE functions on it, buffers at ES:DI.
//! - [`bus`]: [`PcBus`], the program's side of the machine (INT 10h,
//!   ports, memory): all that RAYSVGA sees of it.
//! - [`script`]: BIOS scripts, the same on the model, DOSBox and a real PC.
//! - [`text`]: text mode 03h's cursor, teletype output and PC font.
//!
//! A program drives it as a DOS program would:
//!
//! ```
//! use vesaray::vesa::screen::frame;
//! use vesaray::vesa::{CardConfig, Machine, Regs, VBE_OK};
//!
//! let mut pc = Machine::new(CardConfig::new(1024, 16).unwrap());
//! // 4F02h: 800x600 in 16 colours.
//! let mut r = Regs { ax: 0x4F02, bx: 0x102, ..Regs::default() };
//! pc.int10(&mut r);
//! assert_eq!(r.ax, VBE_OK);
//! // Write mode 2, bit mask 80h: the first pixel of line 0 in colour 4.
//! pc.out_u8(0x3CE, 5);
//! pc.out_u8(0x3CF, 2);
//! pc.out_u8(0x3CE, 8);
//! pc.out_u8(0x3CF, 0x80);
//! pc.read_u8(0xA000, 0); // load the latches
//! pc.write_u8(0xA000, 0, 4);
//! let screen = frame(&pc.card);
//! assert_eq!(screen.pixels[0], 0xAA0000); // red through the default palette
//! assert_eq!(screen.pixels[1], 0x000000);
//! ```

pub mod attribute;
pub mod banked;
pub mod bios;
pub mod bus;
pub mod card;
pub mod dac;
pub mod graphics;
mod indexed;
pub mod info;
pub mod machine;
pub mod mode_number;
pub mod modes;
pub mod probe;
pub mod screen;
pub mod script;
pub mod sequencer;
pub mod text;

pub use bios::{Machine, Regs, VBE_FAILED, VBE_OK};
pub use bus::PcBus;
pub use card::{Card, CardConfig, ConfigError, DisplayError, VideoMode};
pub use dac::Dac;
pub use info::{ModeInfo, VbeInfo};
pub use modes::{MemoryModel, VesaMode, MODES};
