//! Pacing a run: as fast as it traces, or at the speed of a 486 as the
//! [cost model](crate::live::cost) estimates it.

use std::fmt;
use std::str::FromStr;
use std::time::Duration;

use crate::live::cost::{CostModel, Work};

/// How fast a run is shown (`--speed`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// As fast as it traces (`instant`).
    Instant,
    /// A 486DX at 33 MHz (`486dx33`).
    Dx33,
    /// A 486SX at 25 MHz (`486sx25`).
    Sx25,
    /// N times the 486DX-33 estimate (`Nx`, e.g. `4x` or `0.5x`).
    Times(f64),
}

/// The slowest `Nx`: 0.01 times the 486DX-33 (a GIF's frames and a
/// window's waits grow as the speed falls; see also
/// `live::animation::MAX_GIF_FRAMES`).
pub const MIN_TIMES: f64 = 0.01;

/// The fastest `Nx`: a million times the 486DX-33.
pub const MAX_TIMES: f64 = 1e6;

/// A `--speed` value that is not one of the accepted forms.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{0}` is not a speed: use instant, 486dx33, 486sx25 or Nx (N times the 486DX-33, from {MIN_TIMES} to {MAX_TIMES}, e.g. 4x)"
)]
pub struct SpeedError(pub String);

impl FromStr for Speed {
    type Err = SpeedError;
    fn from_str(s: &str) -> Result<Speed, SpeedError> {
        let t = s.trim().to_ascii_lowercase();
        match t.as_str() {
            "instant" => return Ok(Speed::Instant),
            "486dx33" | "dx33" | "486dx" => return Ok(Speed::Dx33),
            "486sx25" | "sx25" | "486sx" => return Ok(Speed::Sx25),
            _ => {}
        }
        t.strip_suffix('x')
            .and_then(|n| n.parse::<f64>().ok())
            .filter(|n| (MIN_TIMES..=MAX_TIMES).contains(n))
            .map(Speed::Times)
            .ok_or_else(|| SpeedError(crate::scene::quote::quote(s)))
    }
}

impl fmt::Display for Speed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Speed::Instant => write!(f, "instant"),
            Speed::Dx33 => write!(f, "486dx33"),
            Speed::Sx25 => write!(f, "486sx25"),
            Speed::Times(n) => write!(f, "{n}x"),
        }
    }
}

impl Speed {
    /// The machine whose estimate the title bar shows.
    pub fn model(&self) -> &'static CostModel {
        match self {
            Speed::Sx25 => &CostModel::I486SX_25,
            _ => &CostModel::I486DX_33,
        }
    }

    /// How many times faster than [`model`](Self::model) the run is shown
    /// (`None`: not paced).
    pub fn factor(&self) -> Option<f64> {
        match self {
            Speed::Instant => None,
            Speed::Dx33 | Speed::Sx25 => Some(1.0),
            Speed::Times(n) => Some(*n),
        }
    }
}

/// Keeps the emulated clock: the 486 time of the work done so far, and
/// when (in paced time since the start) each step is due.
#[derive(Debug, Clone)]
pub struct Pacer {
    speed: Speed,
    work: Work,
    estimate_s: f64,
}

impl Pacer {
    /// A pacer at `speed`, at time zero.
    pub fn new(speed: Speed) -> Pacer {
        Pacer {
            speed,
            work: Work::default(),
            estimate_s: 0.0,
        }
    }

    /// The speed.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// Adds the work of one step (a row).
    pub fn add(&mut self, w: &Work) {
        self.work = self.work.plus(w);
        self.estimate_s += self.speed.model().seconds(w);
    }

    /// The work so far.
    pub fn work(&self) -> &Work {
        &self.work
    }

    /// The 486 estimate of the work so far, in seconds.
    pub fn estimate_s(&self) -> f64 {
        self.estimate_s
    }

    /// When the work so far is due, in paced time since the start
    /// (`None` when not paced).
    pub fn due(&self) -> Option<Duration> {
        self.speed
            .factor()
            .map(|f| Duration::from_secs_f64((self.estimate_s / f).min(1e9)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pacer_divides_the_estimate_by_the_factor() {
        let w = Work {
            div: 33_000_000 / 73,
            ..Work::default()
        };
        let mut p = Pacer::new(Speed::Times(2.0));
        p.add(&w);
        let due = p.due().unwrap().as_secs_f64();
        assert!((due - p.estimate_s() / 2.0).abs() < 1e-9);
        assert!(Pacer::new(Speed::Instant).due().is_none());
    }
}
