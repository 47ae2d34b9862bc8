//! The figures of a run, like the paper's: Figs 2.1-2.3 for the second-order example and
//! the BS-vs-CFBS comparison for the yaw study.

use super::plot::{draw, Panel, Series, Style};
use super::OutputError;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;
use std::collections::HashMap;
use std::path::Path;

/// Most points drawn per curve.
const MAX_POINTS: usize = 6000;

/// Every named signal (states, outputs, `V`) of a trace at a subset of its rows.
pub struct Columns {
    /// Times.
    pub t: Vec<f64>,
    /// Active behavior of each row.
    pub behavior: Vec<usize>,
    /// Signal name -> values.
    pub by_name: HashMap<String, Vec<f64>>,
    /// Switch times.
    pub marks: Vec<f64>,
    /// The trace rows sampled.
    pub rows: Vec<usize>,
}

impl Columns {
    /// Samples `trace` of mission `m` at no more than [`MAX_POINTS`] rows.
    pub fn new<S: ClosedLoop>(m: &Mission<S>, trace: &Trace) -> Self {
        let stride = trace.len().div_ceil(MAX_POINTS).max(1);
        let mut rows: Vec<usize> = (0..trace.len()).step_by(stride).collect();
        for a in &trace.activations {
            rows.push(a.row_start);
            rows.push(a.row_end - 1);
        }
        rows.sort_unstable();
        rows.dedup();
        let output_names = m.system.output_names();
        let mut by_name: HashMap<String, Vec<f64>> = HashMap::new();
        let mut behavior = Vec::with_capacity(rows.len());
        for &k in &rows {
            let mode = &m.planner.segments[trace.segment[k]].mode;
            behavior.push(crate::system::Behavior::index(m.system.behavior_of(mode)));
            for (name, v) in trace.state_names.iter().zip(trace.state(k)) {
                by_name.entry(name.clone()).or_default().push(*v);
            }
            for (name, v) in output_names.iter().zip(m.system.outputs(mode, trace.t[k], trace.state(k))) {
                by_name.entry(name.clone()).or_default().push(v);
            }
            for (b, name) in trace.behavior_names.iter().enumerate() {
                by_name.entry(format!("V_{name}")).or_default().push(trace.v(k, b));
            }
        }
        Self {
            t: rows.iter().map(|&k| trace.t[k]).collect(),
            behavior,
            by_name,
            marks: trace.switches.iter().map(|s| s.t).collect(),
            rows,
        }
    }

    /// `per_row` (one value per trace row) at the sampled rows.
    pub fn sample(&self, per_row: &[f64]) -> Vec<f64> {
        self.rows.iter().map(|&k| per_row.get(k).copied().unwrap_or(f64::NAN)).collect()
    }

    /// The values of `name`.
    pub fn get(&self, name: &str) -> Vec<f64> {
        self.by_name.get(name).cloned().unwrap_or_else(|| vec![f64::NAN; self.t.len()])
    }

    /// The values of `name` where behavior `b` is active, NaN elsewhere.
    pub fn only_in(&self, name: &str, b: usize) -> Vec<f64> {
        self.get(name)
            .into_iter()
            .zip(&self.behavior)
            .map(|(v, &bb)| if bb == b { v } else { f64::NAN })
            .collect()
    }

    /// A curve of these values against time.
    pub fn series(&self, label: &str, y: Vec<f64>, style: Style) -> Series {
        Series {
            label: label.to_string(),
            x: self.t.clone(),
            y,
            style,
        }
    }
}

/// Figs 2.1-2.3 of the second-order example into `dir`; returns the file names.
pub fn second_order<S: ClosedLoop>(dir: &Path, m: &Mission<S>, trace: &Trace) -> Result<Vec<String>, OutputError> {
    let c = Columns::new(m, trace);
    let (b1, _b2) = (0, 1);
    let fig1 = [
        Panel {
            title: "x1: state, command, filtered command (B1 only for the commands)".into(),
            y_label: "x1".into(),
            series: vec![
                c.series("x1", c.get("x1"), Style::Actual),
                c.series("x1c_o (command)", c.only_in("x1c_o", b1), Style::Command),
                c.series("x1c (filtered)", c.only_in("x1c", b1), Style::Filtered),
            ],
        },
        Panel {
            title: "x2: state, command, filtered command".into(),
            y_label: "x2".into(),
            series: vec![
                c.series("x2", c.get("x2"), Style::Actual),
                c.series("x2c_o (command)", c.get("x2c_o"), Style::Command),
                c.series("x2c (filtered)", c.get("x2c"), Style::Filtered),
            ],
        },
    ];
    let fig2 = [
        Panel {
            title: "Tracking error x1b and compensated error nu1 (B1)".into(),
            y_label: "error".into(),
            series: vec![
                c.series("x1b = x1 - x1c", c.only_in("x1b", b1), Style::Actual),
                c.series("nu1 = x1b - xi1", c.only_in("nu1", b1), Style::Other(1)),
            ],
        },
        Panel {
            title: "Filter compensation xi1 (B1)".into(),
            y_label: "xi1".into(),
            series: vec![c.series("xi1", c.only_in("xi1", b1), Style::Actual)],
        },
    ];
    let active_v: Vec<f64> = c
        .get("V_B1")
        .iter()
        .zip(c.get("V_B2"))
        .zip(&c.behavior)
        .map(|((v1, v2), &b)| if b == 0 { *v1 } else { v2 })
        .collect();
    let err_norm: Vec<f64> = c
        .get("x1b")
        .iter()
        .zip(c.get("x2b"))
        .zip(&c.behavior)
        .map(|((e1, e2), &b)| if b == 0 { e1.hypot(e2) } else { e2.abs() })
        .collect();
    let fig3 = [
        Panel {
            title: "Lyapunov function of the active behavior".into(),
            y_label: "V".into(),
            series: vec![c.series("V (active behavior)", active_v, Style::Actual)],
        },
        Panel {
            title: "Tracking-error norm ||[x1b, x2b]|| (|x2b| in B2)".into(),
            y_label: "norm".into(),
            series: vec![c.series("||[x1b, x2b]||", err_norm, Style::Other(1))],
        },
    ];
    let figs: [(&str, &str, &[Panel]); 3] = [
        ("fig2_1_states.png", "Fig. 2.1: states vs commands", &fig1),
        ("fig2_2_errors.png", "Fig. 2.2: x1b, nu1 and xi1", &fig2),
        ("fig2_3_lyapunov.png", "Fig. 2.3: Lyapunov function and tracking-error norm", &fig3),
    ];
    let mut files = Vec::new();
    for (name, title, panels) in figs {
        draw(&dir.join(name), title, "time (s)", panels, &c.marks)?;
        files.push(name.to_string());
    }
    Ok(files)
}

/// One CFBS run of the yaw study for the figure: `wn`, times and `psi_CFBS - psi_BS`.
pub struct YawCurve {
    /// Filter natural frequency (rad/s).
    pub wn: f64,
    /// Times.
    pub t: Vec<f64>,
    /// `psi_CFBS - psi_BS` (rad).
    pub diff: Vec<f64>,
}

/// The yaw study's figure: the difference over time for each `wn`, and the log-log fit.
pub fn yaw(dir: &Path, curves: &[YawCurve], max_diff: &[f64], slope: f64, intercept: f64) -> Result<Vec<String>, OutputError> {
    let lw: Vec<f64> = curves.iter().map(|c| c.wn.log10()).collect();
    let ld: Vec<f64> = max_diff.iter().map(|d| d.log10()).collect();
    let fit: Vec<f64> = lw.iter().map(|x| intercept + slope * x).collect();
    let panels = [
        Panel {
            title: "psi_CFBS - psi_BS for each filter natural frequency wn".into(),
            y_label: "rad".into(),
            series: curves
                .iter()
                .enumerate()
                .map(|(k, c)| Series {
                    label: format!("wn = {}", c.wn),
                    x: c.t.clone(),
                    y: c.diff.clone(),
                    style: Style::Other(k),
                })
                .collect(),
        },
        Panel {
            title: format!("log10 max|psi_CFBS - psi_BS| vs log10 wn: fitted slope {slope:.3}"),
            y_label: "log10 max |diff|".into(),
            series: vec![
                Series {
                    label: "measured".into(),
                    x: lw.clone(),
                    y: ld,
                    style: Style::Actual,
                },
                Series {
                    label: format!("fit, slope {slope:.3}"),
                    x: lw,
                    y: fit,
                    style: Style::Command,
                },
            ],
        },
    ];
    let name = "yaw_bs_vs_cfbs.png";
    draw(
        &dir.join(name),
        "Yaw control: CFBS approaches BS as 1/wn (sec. 1.2.1)",
        "time (s)  /  log10 wn (rad/s)",
        &panels,
        &[],
    )?;
    Ok(vec![name.to_string()])
}

/// The AUV figures (like Figs 5.1-5.12, 5.23-5.25, 5.29-5.30) into `dir`.
/// `V~` of the active behavior and its certified ISS bound at every trace row
/// ([`crate::checks::robust::series`]).
pub struct RobustSeries {
    /// `V~`.
    pub v: Vec<f64>,
    /// The bound `B`.
    pub bound: Vec<f64>,
}

/// `log10 x`, NaN for `x <= 0` (a gap in the curve, not a line to minus infinity).
fn log10_or_gap(x: f64) -> f64 {
    if x > 0.0 {
        x.log10()
    } else {
        f64::NAN
    }
}

pub fn auv(dir: &Path, m: &Mission<crate::system::auv::AuvLoop>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError> {
    let c = Columns::new(m, trace);
    let deg = 180.0 / std::f64::consts::PI;
    let scaled = |name: &str, k: f64| -> Vec<f64> { c.get(name).into_iter().map(|v| v * k).collect() };
    let not_b2 = |name: &str, k: f64| -> Vec<f64> {
        scaled(name, k)
            .into_iter()
            .zip(&c.behavior)
            .map(|(v, &b)| if b == 1 { f64::NAN } else { v })
            .collect()
    };
    let triple = |title: &str, unit: &str, state: &str, cmd: &str, filt: &str, k: f64, hide_in_b2: bool| Panel {
        title: title.to_string(),
        y_label: unit.to_string(),
        series: vec![
            c.series(state, scaled(state, k), Style::Actual),
            c.series(
                &format!("{cmd} (command)"),
                if hide_in_b2 { not_b2(cmd, k) } else { scaled(cmd, k) },
                Style::Command,
            ),
            c.series(
                &format!("{filt} (filtered)"),
                if hide_in_b2 { not_b2(filt, k) } else { scaled(filt, k) },
                Style::Filtered,
            ),
        ],
    };
    let track = Panel {
        title: "Track (north vs east); commands during B1/B3".into(),
        y_label: "north (m)".into(),
        series: vec![
            Series {
                label: "vehicle".into(),
                x: c.get("e"),
                y: c.get("n"),
                style: Style::Actual,
            },
            Series {
                label: "command".into(),
                x: not_b2("e_c_o", 1.0),
                y: not_b2("n_c_o", 1.0),
                style: Style::Command,
            },
            Series {
                label: "filtered".into(),
                x: not_b2("e_c", 1.0),
                y: not_b2("n_c", 1.0),
                style: Style::Filtered,
            },
        ],
    };
    let mut position = vec![
        triple("North", "m", "n", "n_c_o", "n_c", 1.0, true),
        triple("East", "m", "e", "e_c_o", "e_c", 1.0, true),
        triple("Depth (down positive)", "m", "d", "d_c_o", "d_c", 1.0, false),
    ];
    if c.behavior.contains(&2) {
        position.push(Panel {
            title: "Standoff from the surface (B3)".into(),
            y_label: "m".into(),
            series: vec![c.series("standoff", c.only_in("standoff", 2), Style::Actual)],
        });
    }
    let attitude = [
        triple("Roll", "deg", "phi", "phi_c_o", "phi_c", deg, false),
        triple("Pitch", "deg", "theta", "theta_c_o", "theta_c", deg, false),
        triple("Yaw", "deg", "psi", "psi_c_o", "psi_c", deg, false),
    ];
    let velocity = [
        triple("Surge u", "m/s", "u", "u_c_o", "u_c", 1.0, false),
        Panel {
            title: "Sway v (passively stable, not controlled)".into(),
            y_label: "m/s".into(),
            series: vec![c.series("v", c.get("v"), Style::Actual)],
        },
        triple("Heave w", "m/s", "w", "w_c_o", "w_c", 1.0, false),
    ];
    let rates = [
        triple("Roll rate p", "deg/s", "p", "p_c_o", "p_c", deg, false),
        triple("Pitch rate q", "deg/s", "q", "q_c_o", "q_c", deg, false),
        triple("Yaw rate r", "deg/s", "r", "r_c_o", "r_c", deg, false),
    ];
    let thrust = [Panel {
        title: format!("Thrust, percent of full (limit {} %)", m.system.plant.thrust_limit_pct),
        y_label: "%".into(),
        series: (0..5)
            .map(|k| c.series(&format!("T{k}"), c.get(&format!("T{k}_pct")), Style::Other(k)))
            .collect(),
    }];
    let active_v: Vec<f64> = (0..c.t.len())
        .map(|k| c.get(&format!("V_{}", trace.behavior_names[c.behavior[k]]))[k])
        .collect();
    let errs = |k: usize| -> f64 {
        let g = |n: &str| c.by_name[n][k];
        let att = (g("phi") - g("phi_c")).powi(2) + (g("theta") - g("theta_c")).powi(2) + (g("psi") - g("psi_c")).powi(2);
        let inner = (g("u") - g("u_c")).powi(2)
            + (g("w") - g("w_c")).powi(2)
            + (g("p") - g("p_c")).powi(2)
            + (g("q") - g("q_c")).powi(2)
            + (g("r") - g("r_c")).powi(2);
        let pos = if c.behavior[k] == 1 {
            (g("d") - g("d_c")).powi(2)
        } else {
            (g("n") - g("n_c")).powi(2) + (g("e") - g("e_c")).powi(2) + (g("d") - g("d_c")).powi(2)
        };
        (pos + att + inner).sqrt()
    };
    let log = |v: &[f64]| -> Vec<f64> { c.sample(v).into_iter().map(log10_or_gap).collect() };
    let lyap = [
        Panel {
            title: "Lyapunov function of the active behavior (log10)".into(),
            y_label: "log10 V".into(),
            series: vec![c.series("V (active)", active_v.into_iter().map(log10_or_gap).collect(), Style::Actual)],
        },
        Panel {
            title: "V~ = nu^T P~ nu of the active behavior and its certified ISS bound (log10)".into(),
            y_label: "log10 V~".into(),
            series: vec![
                c.series("V~", log(&robust.v), Style::Actual),
                c.series("certified bound B(t)", log(&robust.bound), Style::Filtered),
            ],
        },
        Panel {
            title: "Tracking-error norm ||x_bar|| of the active behavior".into(),
            y_label: "norm".into(),
            series: vec![c.series("||x_bar||", (0..c.t.len()).map(errs).collect(), Style::Other(1))],
        },
    ];
    let mut files = Vec::new();
    draw(&dir.join("auv_track.png"), "2-D position", "east (m)", &[track], &[])?;
    files.push("auv_track.png".to_string());
    let figs: [(&str, &str, &[Panel]); 6] = [
        ("auv_position.png", "Position (and standoff)", &position),
        ("auv_attitude.png", "Attitude", &attitude),
        ("auv_velocity.png", "Body velocities", &velocity),
        ("auv_rates.png", "Angular rates", &rates),
        ("auv_thrust.png", "Thrusters", &thrust),
        ("auv_lyapunov.png", "Lyapunov function and tracking-error norm", &lyap),
    ];
    for (name, title, panels) in figs {
        draw(&dir.join(name), title, "time (s)", panels, &c.marks)?;
        files.push(name.to_string());
    }
    Ok(files)
}
