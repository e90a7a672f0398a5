//! The commands of the `vesaray` binary, one module each.

pub mod args;
pub mod modes;
pub mod play;
pub mod render;
pub mod replay;
pub mod testcard;
