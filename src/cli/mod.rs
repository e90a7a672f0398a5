//! The commands of the `vesaray` binary, one module each.

pub mod args;
pub mod bench;
pub mod bios_script;
pub mod docs;
pub mod estimate;
pub mod hints;
pub mod inspect;
pub mod man;
pub mod modes;
pub mod palette;
pub mod play;
pub mod progress;
pub mod render;
pub mod replay;
pub mod replay_outputs;
pub mod stdout;
pub mod testcard;
