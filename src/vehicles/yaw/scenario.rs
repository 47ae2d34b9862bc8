//! The land-vehicle yaw study (sec. 1.2.1): BS against CFBS over a set of filter natural
//! frequencies. See `docs/SCENARIOS.md`.

use crate::fault::Fault;
use crate::filter::{CommandFilter, FilterLimits};
use crate::planner::signal::Signal;
use crate::planner::{Planner, Segment, SegmentEnd, Supervision};
use crate::poly::Poly;
use crate::scenario::limits::{self, magnitude};
use crate::scenario::{positive, FieldError};
use crate::sim::Mission;
use crate::system::ClosedLoop;
use crate::vehicles::yaw::closed_loop::{YawLoop, YawMode, YawVariant};
use crate::vehicles::yaw::controller::{YawController, YawGains};
use crate::vehicles::yaw::plant::YawPlant;
use serde::Deserialize;

crate::vehicle::schema::scenario_schema! {
    /// The file's fields, as written.
    pub struct Raw {
        wn: Vec<f64>,
        zeta: f64,
        slope_range: [f64; 2],
        plant: RawPlant,
        gains: RawGains,
        command: RawCommand,
        #[serde(default)]
        initial: RawInitial
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlant {
    f: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGains {
    k_psi: f64,
    k_r: f64,
    ki_r: f64,
    p2r: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCommand {
    psi_c: Signal,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    #[serde(default)]
    psi: f64,
    #[serde(default)]
    r: f64,
    #[serde(default)]
    e_r: f64,
}

/// A checked yaw study.
#[derive(Clone, Debug)]
pub struct YawScenario {
    /// Name, text, faults and notes.
    pub header: crate::vehicle::schema::Header,
    /// The conventional-backstepping run.
    pub backstepping: Mission<YawLoop>,
    /// One CFBS run per natural frequency, in the order of `wn`.
    pub cfbs: Vec<(f64, Mission<YawLoop>)>,
    /// Accepted range of the fitted log-log slope of `max |psi_CFBS - psi_BS|` against `wn`.
    pub slope_range: [f64; 2],
}

impl YawScenario {
    /// The study with `faults` applied to every run. Only `drop-backstepping` applies to a
    /// single-behavior loop; the others are rejected with a reason.
    pub fn with_faults(&self, faults: &[Fault]) -> Result<Self, FieldError> {
        let mut s = self.clone();
        for f in faults {
            match f {
                Fault::DropBackstepping => {
                    s.backstepping.system.controller.drop_backstepping = true;
                    for (_, m) in &mut s.cfbs {
                        m.system.controller.drop_backstepping = true;
                    }
                }
                Fault::FlipRollSign => {
                    return Err(FieldError::new(
                        "faults",
                        "flip-roll-sign applies to the AUV's thrust allocation only",
                    ))
                }
                Fault::UnderestimatedDrag => return Err(FieldError::new("faults", "underestimated-drag applies to the AUV's model only")),
                &Fault::NavIgnoreGyroBias | &Fault::NavFlipDvlBeam => return Err(crate::fault::no_navigation_filter(*f)),
                Fault::SkipFilterReset | Fault::ZeroDwell => {
                    return Err(FieldError::new(
                        "faults",
                        format!("{f} needs a mission that switches; the yaw study has one behavior"),
                    ))
                }
                Fault::DropIntegral => {
                    return Err(FieldError::new(
                        "faults",
                        "drop-integral needs integral action; the yaw study's controller (1.19) has none",
                    ))
                }
            }
        }
        Ok(s)
    }
}

/// Checks every field and builds the study.
pub fn build(raw: Raw) -> Result<YawScenario, FieldError> {
    debug_assert_eq!(raw.example, "yaw");
    let f = Poly::parse(&raw.plant.f, &["r"]).map_err(|e| FieldError::new("plant.f", format!("\"{}\": {e}", raw.plant.f)))?;
    let zeta = positive("zeta", raw.zeta)?;
    if raw.wn.len() < 2 {
        return Err(FieldError::new("wn", "give at least two natural frequencies to fit a slope"));
    }
    for (k, w) in raw.wn.iter().enumerate() {
        positive(&format!("wn[{k}]"), *w)?;
    }
    let [lo, hi] = raw.slope_range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(FieldError::new("slope_range", format!("needs finite low < high, got [{lo}, {hi}]")));
    }
    let psi_c = raw.command.psi_c.clone();
    psi_c.validate().map_err(|e| e.within("command.psi_c"))?;
    limits::signal("command.psi_c", &psi_c, 1.0, limits::MAX_ANGLE_DEG.to_radians(), "rad")?;
    if !psi_c.is_smooth() {
        return Err(FieldError::new(
            "command.psi_c",
            "conventional backstepping needs two derivatives of the command: use a constant or a sine",
        ));
    }
    let config = crate::scenario::sim_config(raw.dt, raw.t_end, 0)?;
    let initial = [
        magnitude("initial.psi", raw.initial.psi, limits::MAX_ANGLE_DEG.to_radians(), "rad")?,
        magnitude("initial.r", raw.initial.r, limits::MAX_RATE_DEG.to_radians(), "rad/s")?,
        magnitude("initial.e_r", raw.initial.e_r, limits::MAX_INTEGRAL_ERROR, "rad")?,
    ];
    let mission = |variant, wn: f64| -> Result<Mission<YawLoop>, FieldError> {
        let filter = CommandFilter::new(wn, zeta, FilterLimits::NONE).map_err(|e| FieldError::new(e.field, e.reason))?;
        let gains = YawGains {
            k_psi: raw.gains.k_psi,
            k_r: raw.gains.k_r,
            ki_r: raw.gains.ki_r,
            p2r: raw.gains.p2r,
            filter,
        };
        gains.validate().map_err(|e| FieldError::new(e.field, e.reason).within("gains"))?;
        let system = YawLoop {
            plant: YawPlant { f: f.clone() },
            controller: YawController {
                f: f.clone(),
                gains,
                drop_backstepping: false,
            },
            variant,
            command: psi_c.clone(),
        };
        let mut z0 = vec![0.0; system.state_names().len()];
        z0[..3].copy_from_slice(&initial);
        Ok(Mission {
            system,
            planner: Planner {
                segments: vec![Segment {
                    mode: YawMode,
                    end: SegmentEnd::Duration(raw.t_end),
                }],
                min_dwell: raw.t_end,
                hysteresis: 0.0,
                reset_on_switch: true,
                supervision: Supervision::Sequence,
            },
            initial: z0,
            config,
            required_dwell: raw.t_end,
            zeno_window: raw.t_end,
        })
    };
    let backstepping = mission(YawVariant::Backstepping, raw.wn[0])?;
    let cfbs = raw
        .wn
        .iter()
        .map(|&w| Ok((w, mission(YawVariant::Cfbs, w)?)))
        .collect::<Result<Vec<_>, FieldError>>()?;
    let s = YawScenario {
        header: raw.header("yaw BS vs CFBS", Vec::new()),
        backstepping,
        cfbs,
        slope_range: raw.slope_range,
    };
    s.with_faults(&s.header.faults)?;
    Ok(s)
}
