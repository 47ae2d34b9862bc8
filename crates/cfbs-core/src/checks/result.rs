//! What a check gives: its name ([`CheckId`]), its status and figures ([`CheckResult`]),
//! and the tolerances the checks share.

use serde::Serialize;
use serde_json::{Map, Value};

/// Largest relative residual `|V' + W| / scale` accepted as the identity `V' = -W`.
pub const DERIVATIVE_TOLERANCE: f64 = 1e-9;

/// Rise of `V` accepted along a trace, relative to the largest `V` of the activation
/// (plus [`TRACE_ABS_TOLERANCE`]): the RK4 local error at the scenario's step, not slack
/// in the theorem. See `docs/CHECKS.md` for how it was measured.
pub const TRACE_REL_TOLERANCE: f64 = 1e-9;

/// Absolute floor of the trace tolerance, for activations where `V` is ~0.
pub const TRACE_ABS_TOLERANCE: f64 = 1e-12;

/// Which check a result is from. Serializes (and displays) as its snake-case name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckId {
    /// The run could not be simulated to its end.
    Simulation,
    /// [`super::lyapunov_derivative`].
    LyapunovDerivative,
    /// [`super::trace_monotone`].
    LyapunovTrace,
    /// [`super::switching`].
    SwitchingNonincreasing,
    /// [`super::zeno`].
    NoZeno,
    /// [`super::robust`]: `V~` within its ISS bound.
    IssTrace,
    /// [`super::robust`]: each error within its ultimate bound.
    UltimateBound,
    /// [`super::robust`]: each start within the reset gain of the bound before.
    SwitchingIss,
    /// [`super::budget`].
    DisturbanceBudget,
    /// The yaw study's BS-CFBS distance against `1/wn`.
    BsCfbsDistance,
    /// Navigation in the loop: the filter's NEES and each aiding sensor's NIS within their
    /// chi-square bounds.
    NavigationConsistency,
    /// Navigation in the loop: every IMU bias estimate converged in the stated time.
    BiasConvergence,
    /// What happened to the vehicle against the mission's tolerances, and whether the
    /// guarantee the other checks gave implies them.
    MissionOutcome,
    /// [`super::code_proof`]: `V' + W = 0` proved through the code for every state on the
    /// path it takes at the run's proof points.
    IdentityProof,
    /// [`super::code_proof`]: the declared structure proved through the code.
    StructureProof,
}

impl CheckId {
    /// Every check.
    pub const ALL: [CheckId; 15] = [
        CheckId::Simulation,
        CheckId::LyapunovDerivative,
        CheckId::LyapunovTrace,
        CheckId::SwitchingNonincreasing,
        CheckId::NoZeno,
        CheckId::IssTrace,
        CheckId::UltimateBound,
        CheckId::SwitchingIss,
        CheckId::DisturbanceBudget,
        CheckId::BsCfbsDistance,
        CheckId::NavigationConsistency,
        CheckId::BiasConvergence,
        CheckId::MissionOutcome,
        CheckId::IdentityProof,
        CheckId::StructureProof,
    ];

    /// The name in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            CheckId::Simulation => "simulation",
            CheckId::LyapunovDerivative => "lyapunov_derivative",
            CheckId::LyapunovTrace => "lyapunov_trace",
            CheckId::SwitchingNonincreasing => "switching_nonincreasing",
            CheckId::NoZeno => "no_zeno",
            CheckId::IssTrace => "iss_trace",
            CheckId::UltimateBound => "ultimate_bound",
            CheckId::SwitchingIss => "switching_iss",
            CheckId::DisturbanceBudget => "disturbance_budget",
            CheckId::BsCfbsDistance => "bs_cfbs_distance",
            CheckId::NavigationConsistency => "navigation_consistency",
            CheckId::BiasConvergence => "bias_convergence",
            CheckId::MissionOutcome => "mission_outcome",
            CheckId::IdentityProof => "identity_proof",
            CheckId::StructureProof => "structure_proof",
        }
    }
}

impl std::fmt::Display for CheckId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for CheckId {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

/// A check name that is not one of [`CheckId::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown check \"{0}\"")]
pub struct UnknownCheck(pub String);

impl std::str::FromStr for CheckId {
    type Err = UnknownCheck;
    fn from_str(s: &str) -> Result<Self, UnknownCheck> {
        CheckId::ALL
            .into_iter()
            .find(|c| c.as_str() == s)
            .ok_or_else(|| UnknownCheck(s.to_string()))
    }
}

/// A check's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// The claim holds on what was checked.
    Passed,
    /// The claim fails.
    Failed,
    /// The run is outside the theorem's assumptions (noise, current, model error,
    /// saturation): the figures are reported, not judged.
    OutsideAssumptions,
}

/// Outcome of one check. In JSON (`report.json`) its `passed` is `true` or `false` for a
/// check that concluded and `null` for one outside its assumptions (which neither passed
/// nor failed: its counterpart, `covered_by`, judged the run, or nothing did), beside
/// `status`; then its figures, flattened.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckResult {
    /// Which check.
    pub name: CheckId,
    /// The behavior it is about, if any.
    pub behavior: Option<String>,
    /// Whether it passed (`status == passed`).
    pub passed: bool,
    /// The verdict.
    pub status: Status,
    /// One line a person reads.
    pub summary: String,
    /// For a check outside the theorem's assumptions: the robust check of the same behavior
    /// that judged the run instead ([`super::robust::mark_covered`]).
    pub covered_by: Option<CheckId>,
    /// The measured figures.
    pub figures: Map<String, Value>,
}

impl Serialize for CheckResult {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("name", &self.name)?;
        if let Some(b) = &self.behavior {
            map.serialize_entry("behavior", b)?;
        }
        let concluded = (self.status != Status::OutsideAssumptions).then_some(self.passed);
        map.serialize_entry("passed", &concluded)?;
        map.serialize_entry("status", &self.status)?;
        map.serialize_entry("summary", &self.summary)?;
        if let Some(c) = &self.covered_by {
            map.serialize_entry("covered_by", c)?;
        }
        for (k, v) in &self.figures {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// The name of a figure a check reports (its key in `report.json`): what the checks write
/// and what the campaign's margins, the outcome rules and the reports read, so that a
/// misspelt name does not compile. The built-in checks' figures are the constants; a
/// vehicle's own check names its own ([`Figure::own`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Figure(&'static str);

/// The built-in figures, each `NAME = "key"`.
macro_rules! figures {
    ($($name:ident = $key:literal;)+) => {
        impl Figure {
            $(
                #[doc = concat!("`", $key, "`.")]
                pub const $name: Figure = Figure($key);
            )+
            /// Every built-in figure.
            pub const BUILT_IN: &'static [Figure] = &[$(Figure::$name),+];
        }
    };
}

figures! {
    PROOF_POINTS = "proof_points";
    FAILURE_PROBABILITY = "failure_probability";
    DEGREE_BOUND = "degree_bound";
    DECISION_SITES = "decision_sites";
    ACTIVATIONS = "activations";
    ALPHA = "alpha";
    BUDGETS = "budgets";
    DISTURBANCE_BY_DEPARTURE = "disturbance_by_departure";
    MAX_RELATIVE_RESIDUAL_W_GT_1E_6 = "max_relative_residual_w_gt_1e-6";
    CERTIFIED = "certified";
    CONVERGE_WITHIN = "converge_within";
    CONVERGENCE_TIME = "convergence_time";
    COORDINATES = "coordinates";
    ENVELOPE = "envelope";
    EVALUATED_ON = "evaluated_on";
    EXCURSIONS = "excursions";
    FAILURES = "failures";
    FIRST_FAILURE_T = "first_failure_t";
    GAMMA = "gamma";
    GAMMA_INTEGRAL = "gamma_integral";
    LBL_PATHS = "lbl_paths";
    LEFT_ENVELOPE_T = "left_envelope_t";
    MAX_CARRIED_OVER_BOUND = "max_carried_over_bound";
    MAX_CARRIED_OVER_BOUND_T = "max_carried_over_bound_t";
    MAX_DISTURBANCE = "max_disturbance";
    MAX_ERROR_OVER_BOUND = "max_error_over_bound";
    MAX_MEASURED_OVER_BUDGET = "max_measured_over_budget";
    MAX_MEASURED_OVER_BUDGET_T = "max_measured_over_budget_t";
    MAX_RELATIVE_RESIDUAL = "max_relative_residual";
    MAX_RESET_RESIDUAL = "max_reset_residual";
    MAX_RISE = "max_rise";
    MAX_SATURATION_DEFECT = "max_saturation_defect";
    MAX_RISE_T = "max_rise_t";
    MAX_START_OVER_ALLOWED = "max_start_over_allowed";
    MAX_START_OVER_ALLOWED_T = "max_start_over_allowed_t";
    MAX_SWITCHES_IN_WINDOW = "max_switches_in_window";
    MAX_V_OVER_BOUND = "max_v_over_bound";
    MAX_V_OVER_BOUND_LATER = "max_v_over_bound_later";
    MAX_V_OVER_BOUND_LATER_T = "max_v_over_bound_later_t";
    MAX_V_OVER_BOUND_T = "max_v_over_bound_t";
    MAX_VDOT = "max_vdot";
    MEASURED = "measured";
    MEASURED_NOT_BUDGETED = "measured_not_budgeted";
    MIN_DWELL = "min_dwell";
    MIN_TIME_BETWEEN_SWITCHES = "min_time_between_switches";
    NEES = "nees";
    RESET_APPLIED = "reset_applied";
    RESET_DEFECT = "reset_defect";
    RISE_OVER_TOLERANCE = "rise_over_tolerance";
    ROUNDING_LEVEL_SAMPLES = "rounding_level_samples";
    SAMPLES = "samples";
    SATURATED_STATES_LEFT_OUT = "saturated_states_left_out";
    SIGNIFICANCE_PER_TEST = "significance_per_test";
    SLOWEST = "slowest";
    STARTS = "starts";
    STATED_ERROR_BOUNDS = "stated_error_bounds";
    STATED_V_BOUND = "stated_v_bound";
    SWITCHES = "switches";
    TOLERANCE = "tolerance";
    TOLERANCES = "tolerances";
    WINDOW = "window";
    WINDOW_BOUND = "window_bound";
}

impl Figure {
    /// A figure of a vehicle's own check (a sensor's NIS, say), named `key`.
    pub const fn own(key: &'static str) -> Figure {
        Figure(key)
    }

    /// Its key in `report.json`.
    pub const fn key(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

impl CheckResult {
    /// A result with status from `passed`.
    pub fn new(name: CheckId, behavior: Option<String>, passed: bool, summary: String, figures: Vec<(Figure, Value)>) -> Self {
        Self {
            name,
            behavior,
            passed,
            status: if passed { Status::Passed } else { Status::Failed },
            summary,
            covered_by: None,
            figures: figures.into_iter().map(|(k, v)| (k.key().to_string(), v)).collect(),
        }
    }

    /// Figure `f`, if the result has it.
    pub fn figure(&self, f: Figure) -> Option<&Value> {
        self.figures.get(f.key())
    }

    /// Sets figure `f` to `v`.
    pub fn set(&mut self, f: Figure, v: Value) {
        self.figures.insert(f.key().to_string(), v);
    }

    /// Fails the result because a value it compares is not a finite number (`what`: which,
    /// where): a comparison with NaN is false and one of infinities is undecided, so the
    /// check must not pass on them whatever its other figures say.
    pub fn not_finite(mut self, what: &str) -> Self {
        self.passed = false;
        self.status = Status::Failed;
        self.summary = format!(
            "{what}, not a finite number the check can compare (the run left the range of f64): {}",
            self.summary
        );
        self
    }

    /// Relabels the result as outside the theorem's assumptions, for `reason` (a result
    /// already outside them keeps its first reason and notes the second).
    pub fn outside(mut self, reason: &str) -> Self {
        self.passed = false;
        if self.status == Status::OutsideAssumptions {
            self.summary += &format!(" (also: {reason})");
        } else {
            self.status = Status::OutsideAssumptions;
            self.summary = format!("outside the theorem's assumptions ({reason}): {}", self.summary);
        }
        self
    }

    /// Whether this result makes a run fail.
    pub fn fails(&self) -> bool {
        self.status == Status::Failed
    }
}

/// `V`-rise tolerance along a trace for an activation whose largest `V` is `v_max`.
pub fn trace_tolerance(v_max: f64) -> f64 {
    TRACE_REL_TOLERANCE * v_max.abs() + TRACE_ABS_TOLERANCE
}

/// A failing ratio for a summary, with `decimals` decimals up to 1e6 and in exponent form
/// beyond: a run whose numbers grew towards the end of `f64`'s range gives ratios of 1e150,
/// which are not printed as 151 digits.
pub(super) fn times(x: f64, decimals: usize) -> String {
    if x.is_finite() && x.abs() >= 1e6 {
        format!("{x:.decimals$e}")
    } else {
        format!("{x:.decimals$}")
    }
}

/// JSON number, or `null` for a non-finite value.
pub(super) fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

#[cfg(test)]
mod tests {
    /// Plain up to 1e6, exponent form beyond; infinities and NaN as they are.
    #[test]
    fn a_failing_ratio_is_short_however_large() {
        assert_eq!(super::times(2.5, 3), "2.500");
        assert_eq!(super::times(999_999.0, 1), "999999.0");
        assert_eq!(super::times(1e6, 3), "1.000e6");
        assert_eq!(super::times(3.3e150, 3), "3.300e150");
        assert_eq!(super::times(f64::INFINITY, 3), "inf");
        assert_eq!(super::times(f64::NAN, 1), "NaN");
    }

    /// In JSON a check that concluded says whether it passed; one outside its assumptions
    /// says neither (`null`), so that a passing run's report holds no `"passed": false`.
    #[test]
    fn a_check_outside_its_assumptions_neither_passed_nor_failed_in_json() {
        use super::{CheckId, CheckResult, Figure};
        let make = |passed| {
            CheckResult::new(
                CheckId::IssTrace,
                Some("B1".into()),
                passed,
                "s".into(),
                vec![(Figure::ALPHA, 0.5.into())],
            )
        };
        let json = |c: &CheckResult| serde_json::to_value(c).unwrap();
        let passed = json(&make(true));
        assert_eq!(passed["passed"], true);
        assert_eq!(passed["status"], "passed");
        assert_eq!(passed["alpha"], 0.5);
        assert_eq!(passed["behavior"], "B1");
        assert_eq!(json(&make(false))["passed"], false);
        let outside = json(&make(true).outside("left the envelope"));
        assert!(outside["passed"].is_null(), "{outside}");
        assert_eq!(outside["status"], "outside-assumptions");
        assert!(outside.get("covered_by").is_none());
    }

    /// Each built-in figure has its own key, and a key is a name `report.json` can hold.
    #[test]
    fn every_built_in_figure_has_its_own_key() {
        let mut keys: Vec<&str> = super::Figure::BUILT_IN.iter().map(|f| f.key()).collect();
        keys.sort_unstable();
        let n = keys.len();
        keys.dedup();
        assert_eq!(keys.len(), n, "two figures share a key");
        assert!(keys
            .iter()
            .all(|k| !k.is_empty() && k.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || "_-".contains(c))));
    }
}
