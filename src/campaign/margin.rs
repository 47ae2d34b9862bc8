//! The figures a campaign collects from each mission, named by type: per check the figure
//! its verdict is decided on, and the mission's tracking errors.

use crate::checks::{CheckId, CheckResult, Figure};
use crate::outcome::metrics::MissionMetrics;
use serde::{Deserialize, Serialize};

/// Which end of a figure is the bad one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Worst {
    /// Larger is worse.
    High,
    /// Smaller is worse.
    Low,
}

impl Worst {
    /// The other end (where the best value is).
    pub fn opposite(self) -> Worst {
        match self {
            Worst::High => Worst::Low,
            Worst::Low => Worst::High,
        }
    }
}

/// A figure collected per mission (the worst over the mission's behaviors).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Margin {
    /// `lyapunov_derivative`: largest `|V' + W| / scale` among the samples the relative
    /// tolerance decides (fails above 1e-9). A sample above the tolerance but within its
    /// rounding floor holds and is counted apart (`rounding_level_samples`), so a passing
    /// mission's figure is at most the limit: one near it says that the residuals reach the
    /// tolerance there, not that the mission nearly failed.
    DerivativeResidual,
    /// `lyapunov_trace`: largest rise of `V` over its tolerance (fails above 1).
    VRise,
    /// `switching_nonincreasing`: how far a start's `V` is from `V` after the reset.
    ResetDefect,
    /// `no_zeno`: smallest time between switches (s; fails below the dwell).
    Dwell,
    /// `no_zeno`: the dwell the mission's planner keeps and the check holds it to (s): the
    /// limit of [`Margin::Dwell`], one mission's or another's.
    RequiredDwell,
    /// `iss_trace`: largest `V~ / B` (fails above 1).
    IssRatio,
    /// `ultimate_bound`: largest `|nu_i| / bound_i` (fails above 1).
    ErrorBoundRatio,
    /// `switching_iss`: largest start over what the reset gain allows (fails above 1).
    StartRatio,
    /// `disturbance_budget`: largest disturbance of a stated departure over its budget
    /// (fails above 1).
    BudgetRatio,
    /// Largest depth error after the settling time (m).
    DepthError,
    /// Largest horizontal error of B1 after the settling time (m).
    HorizontalError,
    /// Largest roll error after the settling time (deg).
    RollError,
    /// Largest pitch error after the settling time (deg).
    PitchError,
}

impl Margin {
    /// Every margin.
    pub const ALL: [Margin; 13] = [
        Margin::DerivativeResidual,
        Margin::VRise,
        Margin::ResetDefect,
        Margin::Dwell,
        Margin::RequiredDwell,
        Margin::IssRatio,
        Margin::ErrorBoundRatio,
        Margin::StartRatio,
        Margin::BudgetRatio,
        Margin::DepthError,
        Margin::HorizontalError,
        Margin::RollError,
        Margin::PitchError,
    ];

    /// The key in `summary.json` and the histogram's file name.
    pub fn name(self) -> &'static str {
        match self {
            Margin::DerivativeResidual => "derivative_residual",
            Margin::VRise => "v_rise_over_tolerance",
            Margin::ResetDefect => "reset_defect",
            Margin::Dwell => "time_between_switches",
            Margin::RequiredDwell => "required_dwell",
            Margin::IssRatio => "v_over_iss_bound",
            Margin::ErrorBoundRatio => "error_over_ultimate_bound",
            Margin::StartRatio => "start_over_reset_allowance",
            Margin::BudgetRatio => "disturbance_over_budget",
            Margin::DepthError => "depth_error_m",
            Margin::HorizontalError => "horizontal_error_m",
            Margin::RollError => "roll_error_deg",
            Margin::PitchError => "pitch_error_deg",
        }
    }

    /// What it measures, for the reports.
    pub fn description(self) -> &'static str {
        match self {
            Margin::DerivativeResidual => "lyapunov_derivative: |V' + W| / scale where the tolerance decides (limit 1e-9)",
            Margin::VRise => "lyapunov_trace: rise of V over its tolerance (limit 1)",
            Margin::ResetDefect => "switching_nonincreasing: V at a start against V after the reset (relative)",
            Margin::Dwell => "no_zeno: smallest time between switches (s; limit: the dwell)",
            Margin::RequiredDwell => "no_zeno: the dwell the planner keeps (s)",
            Margin::IssRatio => "iss_trace: V~ over its ISS bound, 1 s or more into each activation (limit 1)",
            Margin::ErrorBoundRatio => "ultimate_bound: |nu_i| over its bound (limit 1)",
            Margin::StartRatio => "switching_iss: V~ at a start over the reset allowance (limit 1)",
            Margin::BudgetRatio => "disturbance_budget: a stated departure's disturbance over its budget (limit 1)",
            Margin::DepthError => "largest depth error after 10 s of each activation (m)",
            Margin::HorizontalError => "largest horizontal error of B1 after 10 s (m)",
            Margin::RollError => "largest roll error after 10 s (deg)",
            Margin::PitchError => "largest pitch error after 10 s (deg)",
        }
    }

    /// The value at which its check fails, where it is one number for every mission.
    pub fn limit(self) -> Option<f64> {
        match self {
            Margin::DerivativeResidual => Some(crate::checks::DERIVATIVE_TOLERANCE),
            Margin::VRise | Margin::IssRatio | Margin::ErrorBoundRatio | Margin::StartRatio | Margin::BudgetRatio => Some(1.0),
            _ => None,
        }
    }

    /// Which end is bad.
    pub fn worst(self) -> Worst {
        if self == Margin::Dwell {
            Worst::Low
        } else {
            Worst::High
        }
    }

    /// The check it comes from, the figure's key and the key of the time it refers to, for
    /// the check margins.
    fn check_figure(self) -> Option<(CheckId, Figure, Option<Figure>)> {
        Some(match self {
            Margin::DerivativeResidual => (CheckId::LyapunovDerivative, Figure::MAX_RELATIVE_RESIDUAL, None),
            Margin::VRise => (CheckId::LyapunovTrace, Figure::RISE_OVER_TOLERANCE, Some(Figure::MAX_RISE_T)),
            Margin::ResetDefect => (CheckId::SwitchingNonincreasing, Figure::RESET_DEFECT, None),
            Margin::Dwell => (CheckId::NoZeno, Figure::MIN_TIME_BETWEEN_SWITCHES, None),
            Margin::RequiredDwell => (CheckId::NoZeno, Figure::MIN_DWELL, None),
            Margin::IssRatio => (
                CheckId::IssTrace,
                Figure::MAX_V_OVER_BOUND_LATER,
                Some(Figure::MAX_V_OVER_BOUND_LATER_T),
            ),
            Margin::ErrorBoundRatio => (CheckId::UltimateBound, Figure::MAX_ERROR_OVER_BOUND, None),
            Margin::StartRatio => (
                CheckId::SwitchingIss,
                Figure::MAX_START_OVER_ALLOWED,
                Some(Figure::MAX_START_OVER_ALLOWED_T),
            ),
            Margin::BudgetRatio => (
                CheckId::DisturbanceBudget,
                Figure::MAX_MEASURED_OVER_BUDGET,
                Some(Figure::MAX_MEASURED_OVER_BUDGET_T),
            ),
            _ => return None,
        })
    }

    /// The tracking signal, for the tracking margins.
    fn tracking_signal(self) -> Option<crate::outcome::Signal> {
        use crate::outcome::Signal;
        Some(match self {
            Margin::DepthError => Signal::Depth,
            Margin::HorizontalError => Signal::Horizontal,
            Margin::RollError => Signal::Roll,
            Margin::PitchError => Signal::Pitch,
            _ => return None,
        })
    }

    /// The margin's check figure in one check result, with the time it refers to if the
    /// check gives one.
    pub fn of_check(self, c: &CheckResult) -> Option<(f64, Option<f64>)> {
        let (check, key, t_key) = self.check_figure()?;
        if c.name != check {
            return None;
        }
        let v = c.figure(key)?.as_f64().filter(|v| v.is_finite())?;
        let t = t_key.and_then(|k| c.figure(k)).and_then(|x| x.as_f64());
        Some((v, t))
    }

    /// The worse of two values.
    pub fn worse(self, a: f64, b: f64) -> f64 {
        match self.worst() {
            Worst::High => a.max(b),
            Worst::Low => a.min(b),
        }
    }

    /// This margin over a mission: the worst over its judged checks (a check outside its
    /// theorem's assumptions reports figures nobody holds it to) or its tracking statistics.
    pub fn of_mission(self, checks: &[CheckResult], metrics: Option<&MissionMetrics>) -> Option<f64> {
        if let Some(signal) = self.tracking_signal() {
            return metrics?
                .tracking
                .values()
                .filter_map(|stats| stats.get(&signal))
                .filter(|e| e.samples > 0)
                .map(|e| e.max)
                .reduce(|a, b| a.max(b));
        }
        checks
            .iter()
            .filter(|c| c.status != crate::checks::Status::OutsideAssumptions)
            .filter_map(|c| self.of_check(c).map(|(v, _)| v))
            .reduce(|a, b| self.worse(a, b))
    }

    /// The margin a check's verdict is decided on.
    pub fn for_check(name: CheckId) -> Option<Margin> {
        Margin::ALL
            .into_iter()
            .find(|m| m.check_figure().is_some_and(|(c, _, _)| c == name))
    }
}
