//! `Clock`: the 486 time shown in the title bar.

use super::*;

/// A duration in seconds as `m:ss` (or `h:mm:ss`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock(pub f64);

impl fmt::Display for Clock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = if self.0.is_finite() && self.0 > 0.0 {
            self.0.round() as u64
        } else {
            0
        };
        if s >= 3600 {
            write!(f, "{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
        } else {
            write!(f, "{}:{:02}", s / 60, s % 60)
        }
    }
}
