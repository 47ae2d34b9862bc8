//! The AUV figures, like Figs 5.1-5.12, 5.23-5.25 and 5.29-5.30.

use crate::report::figures::{draw_all, lyapunov_panels, Columns, RobustSeries};
use crate::report::plot::{Panel, Series, Style};
use crate::report::OutputError;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::vehicle::Figures;
use crate::vehicles::auv::controller::AuvBehavior;
use std::path::Path;

impl Figures for crate::vehicles::auv::closed_loop::AuvLoop {
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError> {
        let c = Columns::new(m, trace);
        let deg = 180.0 / std::f64::consts::PI;
        let scaled = |name: &str, k: f64| c.scaled(name, k);
        let not_b2 = |name: &str, k: f64| -> Vec<f64> { c.except_in(scaled(name, k), AuvBehavior::B2) };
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
        if c.ran(AuvBehavior::B3) {
            position.push(Panel {
                title: "Standoff from the surface (B3)".into(),
                y_label: "m".into(),
                series: vec![c.series("standoff", c.only_in("standoff", AuvBehavior::B3), Style::Actual)],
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
                .chain(crate::report::figures::limits(
                    &c,
                    "thrust limit",
                    m.system.plant.thrust_limit_pct.min(100.0),
                ))
                .collect(),
        }];
        let errs = |k: usize| -> f64 {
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
        };
        let [v_panel, bound_panel] = lyapunov_panels(&c, trace, robust);
        let lyap = [
            v_panel,
            bound_panel,
            Panel {
                title: "Tracking-error norm ||x_bar|| of the active behavior".into(),
                y_label: "norm".into(),
                series: vec![c.series("||x_bar||", (0..c.t.len()).map(errs).collect(), Style::Other(1))],
            },
        ];
        let figs: [(&str, &str, &[Panel]); 6] = [
            ("auv_position.png", "Position (and standoff)", &position),
            ("auv_attitude.png", "Attitude", &attitude),
            ("auv_velocity.png", "Body velocities", &velocity),
            ("auv_rates.png", "Angular rates", &rates),
            ("auv_thrust.png", "Thrusters", &thrust),
            ("auv_lyapunov.png", "Lyapunov function and tracking-error norm", &lyap),
        ];
        let mut files = draw_all(dir, &c, ("auv_track.png", "2-D position", "east (m)", track), &figs)?;
        if m.system.navigation.is_some() {
            files.extend(crate::navigation::figures::draw_navigation(dir, &c)?);
        }
        Ok(files)
    }
}
