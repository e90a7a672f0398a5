//! The commands of the `vesaray` binary, one module each.

pub mod args;
pub mod modes;
pub mod render;
pub mod testcard;
