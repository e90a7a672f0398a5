//! The commands of the `vesaray` binary, one module each.

pub mod args;
pub mod inspect;
pub mod modes;
pub mod palette;
pub mod render;
pub mod testcard;
