//! How long a `bench` run will take, said before it starts: the plain
//! path (which tests every object for every ray, as the listing does,
//! and takes seconds a run on the large scenes) is timed once on Figure
//! 1 and scaled by the cost model's estimate of each scene's work; the
//! other paths, which are quicker, are timed once on every scene.

use std::time::Duration;

use crate::live::cost::{sampled_picture_work, CostModel};
use crate::paths::engine::TracePath;
use crate::ray::raytrace::RayTraceError;
use crate::scene::Scene;

use super::{engine, run_once, BenchScene, Repeats};

/// The rows the work estimate counts on each scene (every k-th row, so
/// that about this many are counted).
const COUNTED_ROWS: u32 = 12;

/// The time of `repeats` on a path whose one run takes `one`, as
/// [`super::time_runs`] spends it: runs until `repeats.runs` runs, a new
/// one started only while the budget lasts (at least one).
fn time_of_runs(one: Duration, repeats: &Repeats) -> Duration {
    let most = repeats.runs.max(1) as u32;
    if one.is_zero() {
        return Duration::ZERO;
    }
    // After k runs, k * one has passed; another starts while that is
    // below the budget.
    let within = (repeats.budget.as_secs_f64() / one.as_secs_f64()).ceil();
    let n = (within.max(1.0) as u32).min(most);
    one * n
}

/// The predicted time of [`super::measure`] on `scenes` and `paths`
/// (the prediction's own timed runs and work estimates, about 2 s on the
/// default scenes, not included).
pub fn predict(
    scenes: &[BenchScene],
    paths: &[TracePath],
    repeats: &Repeats,
) -> Result<Duration, RayTraceError> {
    let figure1 = Scene::figure1();
    let threads = repeats.threads;
    let work = |scene: &Scene| {
        let (_, h) = scene.render.resolution();
        let every = (u32::from(h) / COUNTED_ROWS).max(1);
        CostModel::I486DX_33.seconds(&sampled_picture_work(scene, every))
    };
    let figure1_work = work(&figure1).max(f64::MIN_POSITIVE);
    // The plain path is timed once on Figure 1 and scaled; it is the one
    // that can take seconds a run.
    let plain_on_figure1 = if paths.contains(&TracePath::Plain) {
        run_once(&figure1, &engine(TracePath::Plain, threads))?.0
    } else {
        Duration::ZERO
    };
    let mut total = Duration::ZERO;
    for s in scenes {
        // The reference image: one f64 run, timed once here.
        let reference = run_once(&s.scene, &engine(TracePath::F64, threads))?.0;
        total += reference;
        for &path in paths {
            let one = match path {
                TracePath::Plain => plain_on_figure1.mul_f64(work(&s.scene) / figure1_work),
                TracePath::F64 => reference,
                _ => run_once(&s.scene, &engine(path, threads))?.0,
            };
            total += time_of_runs(one, repeats);
        }
    }
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repeats(runs: usize, budget_s: f64) -> Repeats {
        Repeats {
            runs,
            budget: Duration::from_secs_f64(budget_s),
            threads: None,
        }
    }

    /// As `time_runs` counts: short runs stop at the run count, long ones
    /// at the budget, and one run is always made.
    #[test]
    fn runs_stop_at_the_count_or_the_budget() {
        let ms = Duration::from_millis;
        assert_eq!(time_of_runs(ms(10), &repeats(7, 3.0)), ms(70));
        assert_eq!(time_of_runs(ms(1000), &repeats(7, 3.0)), ms(3000));
        assert_eq!(time_of_runs(ms(1200), &repeats(7, 3.0)), ms(3600));
        assert_eq!(time_of_runs(ms(9000), &repeats(7, 3.0)), ms(9000));
        assert_eq!(time_of_runs(ms(5), &repeats(0, 0.0)), ms(5));
    }
}
