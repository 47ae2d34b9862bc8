//! Whether the filter is consistent with what it estimates (Bar-Shalom, Li and
//! Kirubarajan 2001, sec. 5.4): `navigation_consistency` and `bias_convergence`, read off the
//! navigation block of a trace ([`super::columns`]).
//!
//! - **NEES**: the normalized error `e^T P^-1 e` of the 15 error states at every row. Under
//!   consistency each is chi-square with 15 degrees of freedom, mean 15. The samples of one
//!   run are strongly correlated in time (a bias error lasts hundreds of seconds), so the
//!   chi-square bounds of their sum, which assume white samples, would reject a consistent
//!   filter far more often than stated; the mean is held to one sample's bounds instead
//!   ([`nees`]).
//! - **NIS**, per aiding sensor: every innovation's `y^T S^-1 y` (the gated ones too: a
//!   gate that hides a broken model must not hide it from the test). Innovations of a
//!   consistent filter are white, so the sum over the run is chi-square with the sum of
//!   their dimensions.
//! - **Bias convergence**: the time after which every bias estimate stays within its
//!   tolerance of the true bias, against the stated `converge_within`.

use super::columns as col;
use super::config::{ConsistencyConfig, NavigationConfig};
use super::sensor::SensorId;
use crate::checks::Figure;
use crate::checks::{CheckId, CheckResult};
use crate::sim::trace::Trace;
use serde_json::{json, Value};
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

/// One chi-square test: a sum of `samples` normalized squares with `dof` degrees of
/// freedom in all, against its two-sided bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChiSquareTest {
    /// How many samples.
    pub samples: usize,
    /// Their degrees of freedom in all.
    pub dof: f64,
    /// The sum divided by `dof` (1 on average under consistency).
    pub normalized: f64,
    /// Lower bound of `normalized`.
    pub lower: f64,
    /// Upper bound of `normalized`.
    pub upper: f64,
}

impl ChiSquareTest {
    /// The test of `sum` over `samples` samples of `dof` degrees of freedom in all at
    /// `significance`; `None` without samples.
    pub fn new(sum: f64, dof: f64, samples: usize, significance: f64) -> Option<Self> {
        let chi = ChiSquared::new(dof).ok()?;
        Some(ChiSquareTest {
            samples,
            dof,
            normalized: sum / dof,
            lower: chi.inverse_cdf(significance / 2.0) / dof,
            upper: chi.inverse_cdf(1.0 - significance / 2.0) / dof,
        })
    }

    /// Whether the normalized sum lies within its bounds.
    pub fn passed(&self) -> bool {
        self.normalized >= self.lower && self.normalized <= self.upper
    }

    fn figures(&self) -> Value {
        json!({
            "samples": self.samples,
            "dof": self.dof,
            "normalized": self.normalized,
            "lower": self.lower,
            "upper": self.upper,
            "passed": self.passed(),
        })
    }
}

/// The column `offset` of the navigation block starting at `block`, over every row.
fn column(trace: &Trace, block: usize, offset: usize) -> impl Iterator<Item = f64> + '_ {
    (0..trace.len()).map(move |k| trace.state(k)[block + offset])
}

/// The largest standard deviation a consistent filter's NEES batch means (divided by 15)
/// can have: that of one chi-square(15)/15 sample, `sqrt(2/15)`, reached when every sample
/// of a batch is the same.
pub const MAX_BATCH_SPREAD: f64 = 0.365_148_371_670_110_7;

/// The NEES test of a trace's navigation block at `block`: the mean NEES over the run
/// (divided by 15) against the two-sided bounds of one chi-square(15)/15 sample at
/// `significance`, the mean's distribution where its samples are completely correlated.
///
/// One run's samples are far from white, and not only over a batch: an error in a
/// direction the sensors observe slowly (a bias, the heading) keeps its initial draw for
/// much of the run, an offset every batch shares. No split of one run into batches sees
/// it, so bounds from their spread reject a consistent filter far more often than stated
/// (docs/NAVIGATION.md). Reported beside the verdict's bounds: the batch means' (the run
/// cut into `nees_batches` batches of equal duration, the mean held to
/// `1 +- t s / sqrt(B)`, `s` their spread, at most [`MAX_BATCH_SPREAD`], `t` Student's
/// quantile of `B - 1` degrees of freedom), and the white samples' chi-square bounds of
/// `15 K` for `K` samples.
pub fn nees(trace: &Trace, block: usize, cfg: &ConsistencyConfig) -> Option<NeesTest> {
    let b = cfg.nees_batches;
    let t_end = *trace.t.last()?;
    if b < 2 || t_end <= 0.0 {
        return None;
    }
    let (mut sums, mut counts) = (vec![0.0; b], vec![0usize; b]);
    for (k, e) in column(trace, block, col::NEES).enumerate() {
        let i = ((trace.t[k] / t_end * b as f64) as usize).min(b - 1);
        sums[i] += e / 15.0;
        counts[i] += 1;
    }
    if counts.contains(&0) {
        return None;
    }
    let means: Vec<f64> = sums.iter().zip(&counts).map(|(s, n)| s / *n as f64).collect();
    let n = trace.len();
    let mean = sums.iter().sum::<f64>() / n as f64;
    let bm = means.iter().sum::<f64>() / b as f64;
    // a batch mean of chi-square(15)/15 samples has a variance of at most 2/15, however
    // correlated they are: a larger spread is the inconsistency itself, and must not widen
    // the bounds it is tested against
    let spread = (means.iter().map(|m| (m - bm).powi(2)).sum::<f64>() / (b - 1) as f64)
        .sqrt()
        .min(MAX_BATCH_SPREAD);
    let t = StudentsT::new(0.0, 1.0, (b - 1) as f64)
        .ok()?
        .inverse_cdf(1.0 - cfg.significance / 2.0);
    let half = t * spread / (b as f64).sqrt();
    let correlated = ChiSquareTest::new(mean * 15.0, 15.0, n, cfg.significance)?;
    Some(NeesTest {
        batches: b,
        samples: n,
        normalized: mean,
        lower: correlated.lower,
        upper: correlated.upper,
        batch_means: (1.0 - half, 1.0 + half),
        white: ChiSquareTest::new(mean * 15.0 * n as f64, 15.0 * n as f64, n, cfg.significance)?,
    })
}

/// The NEES test ([`nees`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeesTest {
    /// Number of batches.
    pub batches: usize,
    /// Number of NEES samples (every row).
    pub samples: usize,
    /// Mean NEES over the run, divided by 15.
    pub normalized: f64,
    /// Lower bound of `normalized`: one chi-square(15)/15 sample's.
    pub lower: f64,
    /// Upper bound of `normalized`: one chi-square(15)/15 sample's.
    pub upper: f64,
    /// The batch means' bounds, for reference.
    pub batch_means: (f64, f64),
    /// The chi-square test as if the samples were white, for reference.
    pub white: ChiSquareTest,
}

impl NeesTest {
    /// Whether the mean lies within its bounds.
    pub fn passed(&self) -> bool {
        self.normalized >= self.lower && self.normalized <= self.upper
    }

    fn figures(&self) -> Value {
        json!({
            "batches": self.batches,
            "samples": self.samples,
            "normalized": self.normalized,
            "lower": self.lower,
            "upper": self.upper,
            "passed": self.passed(),
            "batch_means_bounds": [self.batch_means.0, self.batch_means.1],
            "white_samples_bounds": [self.white.lower, self.white.upper],
        })
    }
}

/// The NIS test of sensor `s`, with the number of innovations the gate rejected.
pub fn nis(trace: &Trace, block: usize, s: SensorId, cfg: &ConsistencyConfig) -> (Option<ChiSquareTest>, f64) {
    let o = col::sensor(s);
    let (mut sum, mut dof, mut n) = (0.0, 0.0, 0usize);
    for row in updates(trace, block, s) {
        sum += row[0];
        dof += row[1];
        n += 1;
    }
    let rejected = trace
        .state(trace.len().saturating_sub(1))
        .get(block + o + 3)
        .copied()
        .unwrap_or(0.0);
    (ChiSquareTest::new(sum, dof, n, cfg.significance), rejected)
}

/// `navigation_consistency`: the NEES test and the NIS test of each of `sensors`. Passed
/// when every test is made and lies within its bounds; failed when a test that was made
/// lies outside them; otherwise not verified, naming what had no samples (the NEES, or a
/// sensor without innovations).
///
/// `cfg.significance` is the check's: the probability that a consistent filter fails it.
/// Each of its `1 + sensors.len()` tests is made at that divided by their number
/// (Bonferroni), so that the tests together reject a consistent filter at most that often,
/// whatever their dependence; at `cfg.significance` each, five tests would reject one up to
/// five times as often.
pub fn consistency(trace: &Trace, block: usize, cfg: &ConsistencyConfig, sensors: &[SensorId]) -> CheckResult {
    let (tests, overall) = (1 + sensors.len(), cfg.significance);
    let each = ConsistencyConfig {
        significance: cfg.significance / tests as f64,
        ..*cfg
    };
    let cfg = &each;
    let mut figures: Vec<(Figure, Value)> = vec![(Figure::SIGNIFICANCE_PER_TEST, json!(cfg.significance))];
    let mut failed = Vec::new();
    let mut unverified = Vec::new();
    let nees = nees(trace, block, cfg);
    match &nees {
        Some(t) => {
            if !t.passed() {
                failed.push(format!("NEES {:.3} outside [{:.3}, {:.3}]", t.normalized, t.lower, t.upper));
            }
            figures.push((Figure::NEES, t.figures()));
        }
        None => unverified.push("NEES".to_string()),
    }
    for &s in sensors {
        let (test, rejected) = nis(trace, block, s, cfg);
        match test {
            Some(t) => {
                if !t.passed() {
                    failed.push(format!(
                        "{} NIS {:.3} outside [{:.3}, {:.3}]",
                        s.name(),
                        t.normalized,
                        t.lower,
                        t.upper
                    ));
                }
                let mut f = t.figures();
                f["gated"] = json!(rejected);
                figures.push((Figure::own(s.name()), f));
            }
            None => unverified.push(format!("{} (no innovations)", s.name())),
        }
    }
    let passed = nees.is_some() && failed.is_empty();
    let mut summary = if passed {
        let t = nees.as_ref().map_or(f64::NAN, |t| t.normalized);
        format!(
            "NEES/15 = {t:.3} and every sensor's NIS within their bounds ({tests} tests at {:.4} each: {overall} for the check)",
            cfg.significance
        )
    } else if failed.is_empty() {
        "no NEES samples: the filter is not verified".to_string()
    } else {
        format!("inconsistent: {}", failed.join("; "))
    };
    if !unverified.is_empty() {
        summary.push_str(&format!("; not verified: {}", unverified.join(", ")));
    }
    let result = CheckResult::new(CheckId::NavigationConsistency, None, passed, summary, figures);
    if !failed.is_empty() {
        return result;
    }
    // nothing failed, but a test that was not made shows nothing: not verified, never passed
    match nees {
        None => result.outside("the run has fewer rows than the NEES test has batches"),
        Some(_) if !unverified.is_empty() => result.outside(&format!("no NIS test of {}", unverified.join(", "))),
        Some(_) => result,
    }
}

/// `bias_convergence`: the time after which every bias estimate stays within its
/// tolerance, against `converge_within`. Failed when some estimate is outside it at the
/// end of the run, or converges later than stated.
pub fn bias_convergence(trace: &Trace, block: usize, cfg: &ConsistencyConfig) -> CheckResult {
    let tol = |i: usize| {
        if i < 3 {
            cfg.accel_bias_tolerance
        } else {
            cfg.gyro_bias_tolerance.to_radians()
        }
    };
    let t_end = trace.t.last().copied().unwrap_or(0.0);
    let mut worst = (0.0f64, 0usize);
    let mut settled = true;
    for i in 0..6 {
        let mut t_i = 0.0;
        for k in 0..trace.len() {
            let z = trace.state(k);
            if (z[block + col::BIAS_HAT + i] - z[block + col::BIAS + i]).abs() > tol(i) {
                t_i = trace.t[k];
                if k + 1 == trace.len() {
                    settled = false;
                }
            }
        }
        if t_i > worst.0 {
            worst = (t_i, i);
        }
    }
    let names = ["ba_x", "ba_y", "ba_z", "bg_x", "bg_y", "bg_z"];
    let passed = settled && worst.0 <= cfg.converge_within;
    let summary = if !settled {
        format!(
            "bias {} is still outside its tolerance at the end of the run ({t_end:.1} s)",
            names[worst.1]
        )
    } else if passed {
        format!(
            "every bias within tolerance from t = {:.1} s (stated: within {:.0} s)",
            worst.0, cfg.converge_within
        )
    } else {
        format!(
            "bias {} converged only at t = {:.1} s, later than the stated {:.0} s",
            names[worst.1], worst.0, cfg.converge_within
        )
    };
    CheckResult::new(
        CheckId::BiasConvergence,
        None,
        passed,
        summary,
        vec![
            (Figure::CONVERGENCE_TIME, json!(worst.0)),
            (Figure::SLOWEST, json!(names[worst.1])),
            (Figure::CONVERGE_WITHIN, json!(cfg.converge_within)),
        ],
    )
}

/// Both navigation checks of a trace whose navigation block starts at `block`, with the
/// aiding sensors `nav` has.
pub fn checks(trace: &Trace, block: usize, nav: &NavigationConfig) -> Vec<CheckResult> {
    if trace.is_empty() {
        return Vec::new();
    }
    let mut consistency = consistency(trace, block, &nav.checks, &nav.sensors());
    if let Some(lbl) = &nav.lbl {
        let (heard, paths) = lbl_paths(trace, block, lbl.transponders.len());
        consistency.summary.push_str(&format!(
            "; LBL: {} of the {paths} acoustic paths of its {} updates blocked by the scene",
            paths - heard,
            paths / lbl.transponders.len().max(1)
        ));
        consistency.figures.insert(
            Figure::LBL_PATHS.key().into(),
            json!({"paths": paths, "heard": heard, "blocked": paths - heard}),
        );
    }
    vec![consistency, bias_convergence(trace, block, &nav.checks)]
}

/// The LBL's acoustic paths over its updates, `(heard, all)`: each update's innovation has
/// one degree of freedom per transponder heard, of `transponders` (a path the scene blocks
/// is not heard; an epoch that hears none makes no update and is not counted).
pub fn lbl_paths(trace: &Trace, block: usize, transponders: usize) -> (usize, usize) {
    let (mut heard, mut n) = (0usize, 0usize);
    for row in updates(trace, block, SensorId::Lbl) {
        heard += row[1] as usize;
        n += 1;
    }
    (heard, n * transponders)
}

/// Sensor `s`'s entries at each row where it made an update (its count rose): the
/// innovation's NIS and degrees of freedom, the count, the gated count.
fn updates(trace: &Trace, block: usize, s: SensorId) -> impl Iterator<Item = &[f64]> + '_ {
    let o = block + col::sensor(s);
    let mut count = 0.0;
    (0..trace.len()).filter_map(move |k| {
        let row = &trace.state(k)[o..o + col::PER_SENSOR];
        (row[2] > count).then(|| {
            count = row[2];
            row
        })
    })
}
