//! Known defects that can be injected into a run, so that every check is shown to fail on
//! a broken controller or planner (mutant tests).

use crate::checks::CheckId;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A deliberately injected defect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fault {
    /// The planner does not apply the Theorem-2/4 reset at a switch (filters keep their
    /// state, `xi` keeps its value). Caught by `switching_nonincreasing`.
    SkipFilterReset,
    /// The backstepping term (`-nu1/p2` in (2.13); `-nu_psi/p2r` in (1.19)) is left out of
    /// the control. Caught by `lyapunov_derivative`.
    DropBackstepping,
    /// The planner drops its minimum dwell and hysteresis and switches on a memoryless
    /// guard that chatters. Caught by `no_zeno`.
    ZeroDwell,
    /// AUV: the allocation's roll row has the sign of (3.12), opposite to the plant's
    /// (3.15). Caught by `lyapunov_derivative`.
    FlipRollSign,
    /// The control law leaves out its integral action (`-Ki e` in (2.13), (2.17),
    /// (4.49)-(4.50)). Caught by `lyapunov_derivative` on a perfect model; under a constant
    /// current, where integral action is what rejects it, by `iss_trace`.
    DropIntegral,
    /// AUV: the controller's model has half the vehicle's drag (every linear and quadratic
    /// drag coefficient), a model error beyond what the scenario states (none, or its
    /// `model_error` factor). The derivative identity holds on the controller's own nominal
    /// loop and `iss_trace` admits whatever disturbance the run had; caught by
    /// `disturbance_budget`: the model error's disturbance exceeds its stated budget.
    UnderestimatedDrag,
    /// Navigation in the loop: the filter's IMU model has no gyro bias (no initial
    /// uncertainty, no random walk), while the gyros have one. Caught by
    /// `navigation_consistency`: the filter is overconfident in its attitude.
    NavIgnoreGyroBias,
    /// Navigation in the loop: the filter takes DVL beam 2 with the wrong sign. Caught by
    /// `navigation_consistency`: the DVL's innovations are far outside their bounds.
    NavFlipDvlBeam,
}

impl Fault {
    /// Every fault, for `--help` texts and tests.
    pub const ALL: [Fault; 8] = [
        Fault::SkipFilterReset,
        Fault::DropBackstepping,
        Fault::ZeroDwell,
        Fault::FlipRollSign,
        Fault::DropIntegral,
        Fault::UnderestimatedDrag,
        Fault::NavIgnoreGyroBias,
        Fault::NavFlipDvlBeam,
    ];

    /// The CLI and scenario name.
    pub fn name(self) -> &'static str {
        match self {
            Fault::SkipFilterReset => "skip-filter-reset",
            Fault::DropBackstepping => "drop-backstepping",
            Fault::ZeroDwell => "zero-dwell",
            Fault::FlipRollSign => "flip-roll-sign",
            Fault::DropIntegral => "drop-integral",
            Fault::UnderestimatedDrag => "underestimated-drag",
            Fault::NavIgnoreGyroBias => "nav-ignore-gyro-bias",
            Fault::NavFlipDvlBeam => "nav-flip-dvl-beam",
        }
    }

    /// The check this fault must make fail.
    pub fn caught_by(self) -> CheckId {
        match self {
            Fault::SkipFilterReset => CheckId::SwitchingNonincreasing,
            Fault::DropBackstepping => CheckId::LyapunovDerivative,
            Fault::ZeroDwell => CheckId::NoZeno,
            Fault::FlipRollSign => CheckId::LyapunovDerivative,
            Fault::DropIntegral => CheckId::LyapunovDerivative,
            Fault::UnderestimatedDrag => CheckId::DisturbanceBudget,
            Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam => CheckId::NavigationConsistency,
        }
    }
}

/// The error for `f`, a defect of the navigation filter, put into a vehicle that runs on
/// its true state and has no navigation filter.
pub fn no_navigation_filter(f: Fault) -> crate::kernel::FieldError {
    crate::kernel::FieldError::new(
        "faults",
        format!("{f} is a defect of the navigation filter, which this vehicle has none of"),
    )
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A fault name that is not one of [`Fault::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown fault '{name}' (expected one of {})", Fault::ALL.map(Fault::name).join(", "))]
pub struct UnknownFault {
    /// The name given.
    pub name: String,
}

impl FromStr for Fault {
    type Err = UnknownFault;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Fault::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| UnknownFault { name: s.to_string() })
    }
}
