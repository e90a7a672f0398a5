//! The other ways to trace the same scene: which tracer a run uses ([`engine`]), the byte-identical [`fast`] path, and the [`robust`] ray/sphere test.
//! May use: [`crate::ray`] (the port they reproduce or vary) and [`crate::scene`]; never the card.

pub mod engine;
pub mod fast;
pub mod robust;
