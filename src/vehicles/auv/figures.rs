//! The AUV figures, like Figs 5.1-5.12, 5.23-5.25 and 5.29-5.30.

use crate::report::figures::{draw_all, lyapunov_panels, Columns, RobustSeries};
use crate::report::plot::{Panel, Series, Style};
use crate::report::OutputError;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::vehicle::Figures;
use crate::vehicles::auv::closed_loop::{AuvLoop, AuvMode};
use crate::vehicles::auv::controller::AuvBehavior;
use std::path::Path;

/// Degrees per radian.
const DEG: f64 = 180.0 / std::f64::consts::PI;

impl Figures for AuvLoop {
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError> {
        let c = Columns::new(m, trace);
        let limit = m.system.plant.thrust_limit_pct;
        let [v_panel, bound_panel] = lyapunov_panels(&c, trace, robust);
        let lyap = [
            v_panel,
            bound_panel,
            Panel {
                title: "Tracking-error norm ||x_bar|| of the active behavior".into(),
                y_label: "norm".into(),
                series: vec![c.series("||x_bar||", (0..c.t.len()).map(|k| error_norm(&c, k)).collect(), Style::Other(1))],
            },
        ];
        let (position, attitude, velocity, rates) = (
            position(&c, commanded_standoff(&c, m, trace)),
            attitude(&c),
            velocity(&c),
            rates(&c),
        );
        let thrust = thrust(&c, limit);
        let position_title = if c.ran(AuvBehavior::B3) {
            "Position and standoff"
        } else {
            "Position"
        };
        let figs: [(&str, &str, &[Panel]); 6] = [
            ("auv_position.png", position_title, &position),
            ("auv_attitude.png", "Attitude", &attitude),
            ("auv_velocity.png", "Body velocities", &velocity),
            ("auv_rates.png", "Angular rates", &rates),
            ("auv_thrust.png", "Thrusters", &thrust),
            ("auv_lyapunov.png", "Lyapunov function and tracking-error norm", &lyap),
        ];
        let mut files = draw_all(dir, &c, ("auv_track.png", "2-D position", "east (m)", track(&c)), &figs)?;
        if m.system.navigation.is_some() {
            files.extend(crate::navigation::figures::draw_navigation(dir, &c)?);
        }
        Ok(files)
    }
}

/// Signal `name` times `k`, with gaps while B2 runs (whose commands it does not have).
fn not_b2(c: &Columns<AuvBehavior>, name: &str, k: f64) -> Vec<f64> {
    c.except_in(c.scaled(name, k), AuvBehavior::B2)
}

/// A state with its command and filtered command, times `k`; the commands hidden during
/// B2 when `hide_in_b2`.
fn triple(c: &Columns<AuvBehavior>, (title, unit): (&str, &str), [state, cmd, filt]: [&str; 3], k: f64, hide_in_b2: bool) -> Panel {
    let command = |name: &str| if hide_in_b2 { not_b2(c, name, k) } else { c.scaled(name, k) };
    Panel {
        title: title.to_string(),
        y_label: unit.to_string(),
        series: vec![
            c.series(state, c.scaled(state, k), Style::Actual),
            c.series(&format!("{cmd} (command)"), command(cmd), Style::Command),
            c.series(&format!("{filt} (filtered)"), command(filt), Style::Filtered),
        ],
    }
}

/// North against east: the vehicle, and its commands during B1 and B3.
fn track(c: &Columns<AuvBehavior>) -> Panel {
    let curve = |label: &str, (x, y): (Vec<f64>, Vec<f64>), style| Series {
        label: label.into(),
        x,
        y,
        style,
    };
    Panel {
        title: "Track (north vs east); commands during B1/B3".into(),
        y_label: "north (m)".into(),
        series: vec![
            curve("vehicle", (c.get("e"), c.get("n")), Style::Actual),
            curve("command", (not_b2(c, "e_c_o", 1.0), not_b2(c, "n_c_o", 1.0)), Style::Command),
            curve("filtered", (not_b2(c, "e_c", 1.0), not_b2(c, "n_c", 1.0)), Style::Filtered),
        ],
    }
}

/// The commanded standoff of B3 at each drawn row (NaN where another behavior runs).
fn commanded_standoff(c: &Columns<AuvBehavior>, m: &Mission<AuvLoop>, trace: &Trace) -> Vec<f64> {
    c.rows
        .iter()
        .map(|&k| match &m.planner.segments[trace.segment[k]].mode {
            AuvMode::B3 { follow, .. } => follow.standoff,
            _ => f64::NAN,
        })
        .collect()
}

/// North, east and depth, and the standoff where B3 ran, with its command.
fn position(c: &Columns<AuvBehavior>, commanded: Vec<f64>) -> Vec<Panel> {
    let mut out = vec![
        triple(c, ("North", "m"), ["n", "n_c_o", "n_c"], 1.0, true),
        triple(c, ("East", "m"), ["e", "e_c_o", "e_c"], 1.0, true),
        triple(c, ("Depth (down positive)", "m"), ["d", "d_c_o", "d_c"], 1.0, false),
    ];
    if c.ran(AuvBehavior::B3) {
        out.push(Panel {
            title: "Standoff from the surface (B3) and its command".into(),
            y_label: "m".into(),
            series: vec![
                c.series("standoff", c.only_in("standoff", AuvBehavior::B3), Style::Actual),
                c.series("commanded standoff", commanded, Style::Command),
            ],
        });
    }
    out
}

/// Roll, pitch and yaw.
fn attitude(c: &Columns<AuvBehavior>) -> [Panel; 3] {
    [
        triple(c, ("Roll", "deg"), ["phi", "phi_c_o", "phi_c"], DEG, false),
        triple(c, ("Pitch", "deg"), ["theta", "theta_c_o", "theta_c"], DEG, false),
        triple(c, ("Yaw", "deg"), ["psi", "psi_c_o", "psi_c"], DEG, false),
    ]
}

/// Surge, sway and heave.
fn velocity(c: &Columns<AuvBehavior>) -> [Panel; 3] {
    [
        triple(c, ("Surge u", "m/s"), ["u", "u_c_o", "u_c"], 1.0, false),
        Panel {
            title: "Sway v (passively stable, not controlled)".into(),
            y_label: "m/s".into(),
            series: vec![c.series("v", c.get("v"), Style::Actual)],
        },
        triple(c, ("Heave w", "m/s"), ["w", "w_c_o", "w_c"], 1.0, false),
    ]
}

/// The body rates.
fn rates(c: &Columns<AuvBehavior>) -> [Panel; 3] {
    [
        triple(c, ("Roll rate p", "deg/s"), ["p", "p_c_o", "p_c"], DEG, false),
        triple(c, ("Pitch rate q", "deg/s"), ["q", "q_c_o", "q_c"], DEG, false),
        triple(c, ("Yaw rate r", "deg/s"), ["r", "r_c_o", "r_c"], DEG, false),
    ]
}

/// The five thrusts in percent of full, with the plant's limit (`limit` %): the horizontal
/// thrusters T0 and T2 (Table 3.1's 1/2 HP) in one panel, the vertical T1, T3 and T4 in
/// another, so that no thruster's curve hides another's.
fn thrust(c: &Columns<AuvBehavior>, limit: f64) -> [Panel; 2] {
    let panel = |title: &str, ks: &[usize]| Panel {
        title: format!("{title}, percent of full (limit {limit} %)"),
        y_label: "%".into(),
        series: ks
            .iter()
            .map(|&k| c.series(&format!("T{k}"), c.get(&format!("T{k}_pct")), Style::Other(k)))
            .chain(crate::report::figures::limits(c, "thrust limit", limit.min(100.0)))
            .collect(),
    };
    [
        panel("Horizontal thrusters T0, T2", &[0, 2]),
        panel("Vertical thrusters T1, T3, T4", &[1, 3, 4]),
    ]
}

/// The norm of the active behavior's tracking errors at drawn row `k`: position (depth
/// alone in B2), attitude, and the inner loops' velocities and rates.
fn error_norm(c: &Columns<AuvBehavior>, k: usize) -> f64 {
    let g = |n: &str| c.at(n, k);
    let att = (g("phi") - g("phi_c")).powi(2) + (g("theta") - g("theta_c")).powi(2) + (g("psi") - g("psi_c")).powi(2);
    let inner = (g("u") - g("u_c")).powi(2)
        + (g("w") - g("w_c")).powi(2)
        + (g("p") - g("p_c")).powi(2)
        + (g("q") - g("q_c")).powi(2)
        + (g("r") - g("r_c")).powi(2);
    let pos = if c.is(k, AuvBehavior::B2) {
        (g("d") - g("d_c")).powi(2)
    } else {
        (g("n") - g("n_c")).powi(2) + (g("e") - g("e_c")).powi(2) + (g("d") - g("d_c")).powi(2)
    };
    (pos + att + inner).sqrt()
}
