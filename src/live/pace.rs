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

/// The steps the speed keys go through, slowest first.
pub const SPEED_STEPS: [Speed; 6] = [
    Speed::Sx25,
    Speed::Dx33,
    Speed::Times(2.0),
    Speed::Times(4.0),
    Speed::Times(10.0),
    Speed::Instant,
];

impl Speed {
    /// How fast it is against the 486DX-33 (the order of [`SPEED_STEPS`]:
    /// the 486SX-25, much slower than the DX, first, `instant` last).
    fn rank(&self) -> f64 {
        match self {
            Speed::Instant => f64::INFINITY,
            Speed::Sx25 => 0.0,
            Speed::Dx33 => 1.0,
            Speed::Times(n) => *n,
        }
    }

    /// The next step of [`SPEED_STEPS`] slower than this (the slowest
    /// stays).
    pub fn slower(&self) -> Speed {
        let rank = self.rank();
        SPEED_STEPS
            .iter()
            .rev()
            .find(|s| s.rank() < rank)
            .copied()
            .unwrap_or(SPEED_STEPS[0])
    }

    /// The next step of [`SPEED_STEPS`] faster than this (`instant`
    /// stays).
    pub fn faster(&self) -> Speed {
        let rank = self.rank();
        SPEED_STEPS
            .iter()
            .find(|s| s.rank() > rank)
            .copied()
            .unwrap_or(Speed::Instant)
    }
}

/// Keeps the emulated clock: the 486 time of the work done so far, and
/// when (in paced time since the start) each step is due.
#[derive(Debug, Clone)]
pub struct Pacer {
    speed: Speed,
    work: Work,
    estimate_s: f64,
    /// The paced time and the estimate when the speed last changed: the
    /// work after it is due from then on, at the new speed.
    since: (Duration, f64),
}

impl Pacer {
    /// A pacer at `speed`, at time zero.
    pub fn new(speed: Speed) -> Pacer {
        Pacer {
            speed,
            work: Work::default(),
            estimate_s: 0.0,
            since: (Duration::ZERO, 0.0),
        }
    }

    /// Goes on at `speed` from `now` (paced time since the start): the
    /// estimate so far is taken again in its machine's time, and what
    /// comes next is due from `now` on.
    pub fn set_speed(&mut self, speed: Speed, now: Duration) {
        self.speed = speed;
        self.estimate_s = speed.model().seconds(&self.work);
        self.since = (now, self.estimate_s);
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
        let (at, base) = self.since;
        self.speed.factor().map(|f| {
            at.saturating_add(Duration::from_secs_f64(
                ((self.estimate_s - base) / f).clamp(0.0, 1e9),
            ))
        })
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

    #[test]
    fn the_speed_keys_step_through_the_models_and_instant() {
        let mut s = Speed::Sx25;
        let mut up = vec![s];
        while s != Speed::Instant {
            s = s.faster();
            up.push(s);
        }
        assert_eq!(up, SPEED_STEPS);
        assert_eq!(Speed::Instant.faster(), Speed::Instant);
        assert_eq!(Speed::Instant.slower(), Speed::Times(10.0));
        assert_eq!(Speed::Dx33.slower(), Speed::Sx25);
        assert_eq!(Speed::Sx25.slower(), Speed::Sx25);
        // A speed between the steps goes to the next one either way.
        assert_eq!(Speed::Times(3.0).faster(), Speed::Times(4.0));
        assert_eq!(Speed::Times(3.0).slower(), Speed::Times(2.0));
    }

    #[test]
    fn a_new_speed_paces_what_comes_next_from_now() {
        let w = Work {
            div: 33_000_000 / 73,
            ..Work::default()
        };
        let mut p = Pacer::new(Speed::Dx33);
        p.add(&w);
        let one = p.due().unwrap();
        p.set_speed(Speed::Times(2.0), one);
        assert_eq!(p.due(), Some(one));
        p.add(&w);
        let two = p.due().unwrap().as_secs_f64();
        assert!((two - one.as_secs_f64() * 1.5).abs() < 1e-6, "{two}");
        // The SX-25 takes the work so far in its own time.
        p.set_speed(Speed::Sx25, Duration::from_secs(9));
        let sx = CostModel::I486SX_25.seconds(p.work());
        assert!((p.estimate_s() - sx).abs() < 1e-9);
    }
}
