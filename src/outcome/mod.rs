//! `mission_outcome`: what happened to the vehicle, against what the mission needed.
//!
//! The stability checks answer the theorem's question (are the Lyapunov, switching, Zeno
//! and ISS conditions met?); this check answers the mission's: did the vehicle stay in
//! control and do its job within the scenario's [`Tolerances`]? Its rules
//! (docs/CHECKS.md):
//!
//! - **failed** when the measured run breaks a tolerance, whatever the theorems say: a
//!   tilt (roll or pitch) past its limit (a tumble), a depth above the surface or below
//!   the floor, an arrival-guarded segment never reached, a compensated tracking error
//!   (`nu`, the error the Lyapunov functions and certified bounds speak of: state minus
//!   filtered command minus the filter compensation `xi`, after the first
//!   [`crate::outcome::metrics::SETTLE`] s of each activation) beyond its tolerance, a
//!   state that is not a finite number;
//! - **not verified** when the run met its tolerances but the guarantee the checks gave does
//!   not imply them: under a departure from the theorem's assumptions (current, noise,
//!   model error, navigation error, thruster saturation) the guarantee is each behavior's
//!   certified bound on the compensated error of each tracked signal, over the rows the
//!   tolerance is measured on, and a bound wider than its tolerance is not a guarantee of
//!   it (the summary says by how much); a behavior without a certified bound there (it
//!   left its envelope) gives none;
//! - **passed** otherwise: every tolerance met and implied (under the theorem's assumptions
//!   by the nominal convergence the Lyapunov checks verify, since `V' = -W` with `W`
//!   positive definite drives every compensated error to 0).

pub mod judge;
pub mod metrics;

use crate::checks::Figure;
use crate::checks::{CheckId, CheckResult, Status};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Largest and RMS absolute value of an error signal.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorStat {
    /// Largest absolute value.
    pub max: f64,
    /// Root mean square.
    pub rms: f64,
    /// Rows counted.
    pub samples: usize,
    /// Time of the largest (s).
    pub max_t: f64,
}

impl ErrorStat {
    /// Adds the row at time `t` whose error is `x` (a NaN error counts as the largest).
    pub fn add(&mut self, x: f64, t: f64) {
        if larger(x.abs(), self.max) || self.samples == 0 {
            (self.max, self.max_t) = (if x.is_nan() { f64::NAN } else { x.abs() }, t);
        }
        self.rms += x * x;
        self.samples += 1;
    }
    /// Adds another's rows (before [`ErrorStat::finish`]).
    pub fn merge(&mut self, o: &ErrorStat) {
        if o.samples > 0 && (larger(o.max, self.max) || self.samples == 0) {
            (self.max, self.max_t) = (o.max, o.max_t);
        }
        self.rms += o.rms;
        self.samples += o.samples;
    }
    pub fn finish(&mut self) {
        if self.samples > 0 {
            self.rms = (self.rms / self.samples as f64).sqrt();
        }
    }
}

/// Whether `x` replaces `max` as the largest: it is larger, or NaN where `max` is not (a NaN
/// error is the largest and stays: it never passes a tolerance).
fn larger(x: f64, max: f64) -> bool {
    !max.is_nan() && x.partial_cmp(&max).is_none_or(|o| o == std::cmp::Ordering::Greater)
}

/// A tracking signal the outcome check and the mission metrics share.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Signal {
    /// Horizontal position error (m).
    #[serde(rename = "horizontal_m")]
    Horizontal,
    /// Depth error (m).
    #[serde(rename = "depth_m")]
    Depth,
    /// Roll error (deg).
    #[serde(rename = "roll_deg")]
    Roll,
    /// Pitch error (deg).
    #[serde(rename = "pitch_deg")]
    Pitch,
    /// Yaw error (deg).
    #[serde(rename = "yaw_deg")]
    Yaw,
}

impl Signal {
    /// Every signal.
    pub const ALL: [Signal; 5] = [Signal::Horizontal, Signal::Depth, Signal::Roll, Signal::Pitch, Signal::Yaw];

    /// The name in reports and files.
    pub fn as_str(self) -> &'static str {
        match self {
            Signal::Horizontal => "horizontal_m",
            Signal::Depth => "depth_m",
            Signal::Roll => "roll_deg",
            Signal::Pitch => "pitch_deg",
            Signal::Yaw => "yaw_deg",
        }
    }

    /// Its unit, for messages.
    pub fn unit(self) -> &'static str {
        match self {
            Signal::Horizontal | Signal::Depth => "m",
            _ => "deg",
        }
    }
}

impl std::fmt::Display for Signal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which arrival-guarded segments the mission needs reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Arrivals {
    /// Every one before the end (a scenario's default).
    Every,
    /// None beyond those the run reached (a campaign's default: its missions are cut at a
    /// fixed length, so the last leg may be cut short; a segment that ended did so at its
    /// waypoint, since its guard is the arrival; a vehicle lost on the last leg fails its
    /// tilt or depth limits instead).
    None,
}

/// What the mission needs (a scenario's `[tolerances]`, a campaign's too); every field has a
/// default (docs/SCENARIOS.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Largest horizontal tracking error (m).
    #[serde(default = "d_horizontal")]
    pub horizontal_m: f64,
    /// Largest depth tracking error (m).
    #[serde(default = "d_depth")]
    pub depth_m: f64,
    /// Largest roll tracking error (deg).
    #[serde(default = "d_angle")]
    pub roll_deg: f64,
    /// Largest pitch tracking error (deg).
    #[serde(default = "d_angle")]
    pub pitch_deg: f64,
    /// Largest yaw tracking error (deg).
    #[serde(default = "d_yaw")]
    pub yaw_deg: f64,
    /// Largest |roll| or |pitch| of the vehicle (deg): past it the vehicle tumbled.
    #[serde(default = "d_tilt")]
    pub tilt_limit_deg: f64,
    /// Least depth (m, down positive): above it the vehicle left the water.
    #[serde(default = "d_min_depth")]
    pub min_depth_m: f64,
    /// Greatest depth (m), if the mission has a floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_depth_m: Option<f64>,
    /// Which waypoints must be reached.
    #[serde(default = "d_arrivals")]
    pub arrivals: Arrivals,
}

fn d_horizontal() -> f64 {
    2.0
}
fn d_depth() -> f64 {
    1.0
}
fn d_angle() -> f64 {
    15.0
}
fn d_yaw() -> f64 {
    15.0
}
fn d_tilt() -> f64 {
    90.0
}
fn d_min_depth() -> f64 {
    -0.25
}
fn d_arrivals() -> Arrivals {
    Arrivals::Every
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            horizontal_m: d_horizontal(),
            depth_m: d_depth(),
            roll_deg: d_angle(),
            pitch_deg: d_angle(),
            yaw_deg: d_yaw(),
            tilt_limit_deg: d_tilt(),
            min_depth_m: d_min_depth(),
            max_depth_m: None,
            arrivals: d_arrivals(),
        }
    }
}

impl Tolerances {
    /// A campaign's default: a scenario's, with [`Arrivals::None`].
    pub fn campaign() -> Self {
        Tolerances {
            arrivals: Arrivals::None,
            ..Tolerances::default()
        }
    }

    /// The tolerance on `s`.
    pub fn tracking(&self, s: Signal) -> f64 {
        match s {
            Signal::Horizontal => self.horizontal_m,
            Signal::Depth => self.depth_m,
            Signal::Roll => self.roll_deg,
            Signal::Pitch => self.pitch_deg,
            Signal::Yaw => self.yaw_deg,
        }
    }

    /// Every field checked (`table`: the field prefix, `tolerances`).
    pub fn validate(&self, table: &str) -> Result<(), crate::scenario::FieldError> {
        use crate::scenario::limits::positive_at_most;
        for s in Signal::ALL {
            positive_at_most(&format!("{table}.{s}"), self.tracking(s), 1e6, s.unit())?;
        }
        positive_at_most(&format!("{table}.tilt_limit_deg"), self.tilt_limit_deg, 180.0, "deg")?;
        crate::scenario::limits::magnitude(&format!("{table}.min_depth_m"), self.min_depth_m, 1e5, "m")?;
        if let Some(d) = self.max_depth_m {
            crate::scenario::limits::magnitude(&format!("{table}.max_depth_m"), d, 1e5, "m")?;
            if d <= self.min_depth_m {
                return Err(crate::scenario::FieldError::new(
                    format!("{table}.max_depth_m"),
                    format!("{d} m must be below min_depth_m ({} m)", self.min_depth_m),
                ));
            }
        }
        Ok(())
    }
}

/// A signal's largest value over a run and when.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// Its time (s).
    pub t: f64,
}

/// What the run did that the outcome rules read besides the tracking errors: the extremes
/// of the vehicle's attitude and depth, its unreached waypoints, a state that was not
/// finite.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Excursions {
    /// Largest |roll| or |pitch| (deg).
    pub max_tilt_deg: Extreme,
    /// Least depth (m).
    pub min_depth_m: Extreme,
    /// Greatest depth (m).
    pub max_depth_m: Extreme,
    /// The arrival-guarded segments the run did not complete.
    pub unreached: Vec<Unreached>,
    /// The first time the state was not a finite number.
    pub non_finite_t: Option<f64>,
}

/// An arrival-guarded segment the run did not complete.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unreached {
    /// The planner segment.
    pub segment: usize,
    /// Whether it was under way when the mission ended (else it never started).
    pub underway: bool,
    /// Distance to its waypoint when it started (m; NaN if it never started).
    pub distance_start: f64,
    /// Distance to its waypoint at the end (m; NaN if it never started).
    pub distance_end: f64,
}

impl Excursions {
    /// The excursions of `trace`, a run of `m`, whose vehicle has its depth at state entry
    /// `depth` and its roll and pitch (rad) at `roll` and `roll + 1`.
    pub fn of<S: crate::system::ClosedLoop>(
        m: &crate::sim::Mission<S>,
        trace: &crate::sim::trace::Trace,
        depth: usize,
        roll: usize,
    ) -> Excursions {
        let deg = 180.0 / std::f64::consts::PI;
        let mut e = Excursions {
            min_depth_m: Extreme {
                value: f64::INFINITY,
                t: f64::NAN,
            },
            max_depth_m: Extreme {
                value: f64::NEG_INFINITY,
                t: f64::NAN,
            },
            ..Excursions::default()
        };
        for k in 0..trace.len() {
            let (t, z) = (trace.t[k], trace.state(k));
            if e.non_finite_t.is_none() && z.iter().any(|x| !x.is_finite()) {
                e.non_finite_t = Some(t);
            }
            let tilt = (z[roll].abs().max(z[roll + 1].abs())) * deg;
            if tilt > e.max_tilt_deg.value {
                e.max_tilt_deg = Extreme { value: tilt, t };
            }
            if z[depth] < e.min_depth_m.value {
                e.min_depth_m = Extreme { value: z[depth], t };
            }
            if z[depth] > e.max_depth_m.value {
                e.max_depth_m = Extreme { value: z[depth], t };
            }
        }
        e.unreached = unreached(m, trace);
        e
    }
}

/// The arrival-guarded segments of `m`'s sequence that `trace` did not complete.
fn unreached<S: crate::system::ClosedLoop>(m: &crate::sim::Mission<S>, trace: &crate::sim::trace::Trace) -> Vec<Unreached> {
    use crate::planner::{Guard, Supervision};
    if m.planner.supervision != Supervision::Sequence || trace.is_empty() {
        return Vec::new();
    }
    let last = trace.activations.last();
    let mut out = Vec::new();
    for s in 0..m.planner.segments.len() {
        let Some(g @ Guard::Arrival { radius, .. }) = m.planner.guard(s) else {
            continue;
        };
        let acts: Vec<_> = trace.activations.iter().enumerate().filter(|(_, a)| a.segment == s).collect();
        let ended = acts.iter().any(|(i, _)| *i + 1 < trace.activations.len());
        if ended {
            continue;
        }
        let underway = last.is_some_and(|a| a.segment == s);
        let (start, end) = match acts.last() {
            Some((_, a)) => {
                let end_row = trace.len() - 1;
                (
                    radius - g.value(a.t_start, trace.state(a.row_start)),
                    radius - g.value(trace.t[end_row], trace.state(end_row)),
                )
            }
            None => (f64::NAN, f64::NAN),
        };
        out.push(Unreached {
            segment: s,
            underway,
            distance_start: start,
            distance_end: end,
        });
    }
    out
}

/// A behavior's guarantee on one tracked signal: the certified bound on its compensated
/// error over the rows the tolerance is measured on, or why there is none.
#[derive(Clone, Debug, PartialEq)]
pub enum Guarantee {
    /// The bound (in the signal's unit).
    Bound(f64),
    /// No certified bound (the reason).
    None(String),
}

/// What the run's checks guarantee, per behavior name and signal, under a departure from the
/// theorem's assumptions; `None` when the run met them (the nominal convergence).
pub type Guarantees = Option<Vec<(String, Signal, Guarantee)>>;

/// Per behavior name and signal, the measured compensated error.
pub type Measured = std::collections::BTreeMap<String, std::collections::BTreeMap<Signal, ErrorStat>>;

/// The `mission_outcome` check of a run: the `measured` compensated error of each signal
/// the mission holds each behavior to, and the run's `excursions`, against `tol`, and
/// `guarantees` (see the module's rules).
pub fn check(tol: &Tolerances, measured: &Measured, excursions: &Excursions, guarantees: &Guarantees) -> CheckResult {
    let x = excursions;
    let mut failures = lost_control(tol, x);
    let measured_figures = beyond_tolerance(tol, measured, &mut failures);
    let (certified, wide) = too_wide(tol, measured, guarantees);
    let figures = vec![
        (Figure::TOLERANCES, serde_json::to_value(tol).unwrap_or(Value::Null)),
        (Figure::EXCURSIONS, serde_json::to_value(x).unwrap_or(Value::Null)),
        (Figure::MEASURED, Value::Object(measured_figures)),
        (Figure::CERTIFIED, Value::Object(certified)),
        (Figure::FAILURES, json!(failures)),
    ];
    if !failures.is_empty() {
        let more = if failures.len() > 3 {
            format!(" (and {} more)", failures.len() - 3)
        } else {
            String::new()
        };
        let summary = format!("the mission failed: {}{more}", failures[..failures.len().min(3)].join("; "));
        return CheckResult::new(CheckId::MissionOutcome, None, false, summary, figures);
    }
    if !wide.is_empty() {
        let more = if wide.len() > 3 {
            format!(" (and {} more)", wide.len() - 3)
        } else {
            String::new()
        };
        let mut r = CheckResult::new(CheckId::MissionOutcome, None, false, String::new(), figures);
        r.status = Status::OutsideAssumptions;
        r.summary = format!(
            "not verified: the run met its tolerances, but the guarantee does not imply them: {}{more}",
            wide[..wide.len().min(3)].join("; ")
        );
        return r;
    }
    let how = if guarantees.is_some() {
        "each tracked signal's certified bound within its tolerance"
    } else {
        "under the theorem's assumptions, where the verified Lyapunov conditions drive every compensated error to 0"
    };
    let summary = format!(
        "the vehicle stayed in control (tilt at most {:.1} deg, depth {:.2} to {:.2} m) and met every tolerance; {how}",
        x.max_tilt_deg.value, x.min_depth_m.value, x.max_depth_m.value
    );
    CheckResult::new(CheckId::MissionOutcome, None, true, summary, figures)
}

/// The ways the run lost the vehicle or its mission: a state that is not a number, a
/// tumble, leaving the water, going below the floor, a waypoint not reached (if every
/// arrival is required).
fn lost_control(tol: &Tolerances, x: &Excursions) -> Vec<String> {
    let mut failures: Vec<String> = Vec::new();
    if let Some(t) = x.non_finite_t {
        failures.push(format!("the state is not a finite number from t = {t:.3} s (the vehicle was lost)"));
    }
    if x.max_tilt_deg.value > tol.tilt_limit_deg || x.max_tilt_deg.value.is_nan() {
        failures.push(format!(
            "the vehicle tumbled: tilt {:.1} deg at t = {:.3} s, past the limit {} deg",
            x.max_tilt_deg.value, x.max_tilt_deg.t, tol.tilt_limit_deg
        ));
    }
    if x.min_depth_m.value < tol.min_depth_m {
        failures.push(format!(
            "the vehicle left the water: depth {:.3} m at t = {:.3} s, above the limit {} m",
            x.min_depth_m.value, x.min_depth_m.t, tol.min_depth_m
        ));
    }
    if let Some(floor) = tol.max_depth_m.filter(|f| x.max_depth_m.value > *f) {
        failures.push(format!(
            "the vehicle went below the floor: depth {:.3} m at t = {:.3} s, below {floor} m",
            x.max_depth_m.value, x.max_depth_m.t
        ));
    }
    for u in x.unreached.iter().filter(|_| tol.arrivals == Arrivals::Every) {
        failures.push(if u.underway {
            format!(
                "the waypoint of segment {} was not reached: {:.3} m left at the end ({:.3} m when it started)",
                u.segment, u.distance_end, u.distance_start
            )
        } else {
            format!(
                "the waypoint of segment {} was never reached (the segment never started)",
                u.segment
            )
        });
    }
    failures
}

/// Each behavior's measured compensated errors against their tolerances: the figures, and
/// a failure in `failures` for each beyond its tolerance.
fn beyond_tolerance(tol: &Tolerances, measured: &Measured, failures: &mut Vec<String>) -> serde_json::Map<String, Value> {
    let mut measured_figures = serde_json::Map::new();
    for (b, stats) in measured {
        let mut row = serde_json::Map::new();
        for (s, e) in stats {
            let limit = tol.tracking(*s);
            row.insert(s.to_string(), json!({"max": num(e.max), "t": num(e.max_t), "tolerance": limit}));
            if !within(e.max, limit) {
                failures.push(format!(
                    "{b}'s compensated {s} error is {:.4} {} at t = {:.3} s, beyond the tolerance {limit} {}",
                    e.max,
                    s.unit(),
                    e.max_t,
                    s.unit()
                ));
            }
        }
        measured_figures.insert(b.clone(), Value::Object(row));
    }
    measured_figures
}

/// The certified bounds against the tolerances of the signals the run measured: the
/// figures, and each bound wider than its tolerance (or missing).
fn too_wide(tol: &Tolerances, measured: &Measured, guarantees: &Guarantees) -> (serde_json::Map<String, Value>, Vec<String>) {
    let mut wide: Vec<String> = Vec::new();
    let mut certified = serde_json::Map::new();
    if let Some(gs) = guarantees {
        for (b, s, g) in gs {
            // a signal the run measured nothing of (no row past the settle time) needs nothing
            let measured_here = measured.get(b).is_some_and(|m| m.contains_key(s));
            if !measured_here {
                continue;
            }
            let limit = tol.tracking(*s);
            let entry = certified.entry(b.clone()).or_insert_with(|| Value::Object(Default::default()));
            match g {
                Guarantee::Bound(v) => {
                    entry[s.as_str()] = json!({"bound": num(*v), "tolerance": limit, "bound_over_tolerance": num(v / limit)});
                    if !within(*v, limit) {
                        wide.push(format!(
                            "{b} {s}: certified bound {} {} is {} x the tolerance {limit}",
                            short(*v),
                            s.unit(),
                            short(v / limit)
                        ));
                    }
                }
                Guarantee::None(why) => {
                    entry[s.as_str()] = json!({"bound": Value::Null, "tolerance": limit, "why": why});
                    wide.push(format!("{b} {s}: no certified bound ({why})"));
                }
            }
        }
    }
    (certified, wide)
}

/// One signal of one behavior as the report lists it: the measured worst compensated error,
/// the certified bound on it (under a departure), the tolerance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GuaranteeRow {
    /// The behavior.
    pub behavior: String,
    /// The signal.
    pub signal: Signal,
    /// Largest measured compensated error after the settle time.
    pub measured: f64,
    /// The certified bound over the same rows, if the run departed from the theorem's
    /// assumptions and the behavior had one.
    pub bound: Option<f64>,
    /// The tolerance.
    pub tolerance: f64,
}

/// The rows of `measured` beside `guarantees`.
pub fn table(tol: &Tolerances, measured: &Measured, guarantees: &Guarantees) -> Vec<GuaranteeRow> {
    let mut rows = Vec::new();
    for (b, stats) in measured {
        for (s, e) in stats {
            let bound = guarantees.iter().flatten().find_map(|(gb, gs, g)| match g {
                Guarantee::Bound(v) if gb == b && gs == s => Some(*v),
                _ => None,
            });
            rows.push(GuaranteeRow {
                behavior: b.clone(),
                signal: *s,
                measured: e.max,
                bound,
                tolerance: tol.tracking(*s),
            });
        }
    }
    rows
}

/// A behavior's certified envelope rate beside the best rate its envelope's vertices allow
/// for the same `P~` (floating point, a report figure).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RateRow {
    /// The behavior.
    pub behavior: String,
    /// The certified rate `alpha`.
    pub certified: f64,
    /// `min over the vertices of lambda_min(P~^-1/2 (-(A^T P~ + P~ A)/2) P~^-1/2)`.
    pub vertex_best: Option<f64>,
    /// The behavior's proved decay rate (its error-rate claim) and the vertex best for its
    /// own `P~`.
    pub decay: Option<(f64, Option<f64>)>,
}

/// A figure for a summary: 3 significant figures, exponent form beyond 1e5.
fn short(x: f64) -> String {
    if x.is_finite() && x.abs() >= 1e5 {
        format!("{x:.2e}")
    } else if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.3}")
    }
}

/// `x <= limit`, false for NaN: a value that is not a number is never within a limit.
fn within(x: f64, limit: f64) -> bool {
    x <= limit
}

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}
