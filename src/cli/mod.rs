//! The commands of the `vesaray` binary, one module each.

pub mod args;
pub mod bench;
pub mod render;
