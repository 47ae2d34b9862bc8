//! The REMUS 100 figures: the survey's track, heading, depth and pitch against their
//! references and filtered commands, surge speed, the actuators, and `V` and `V~` against
//! the certified bound.

use super::closed_loop::RemusLoop;
use crate::report::figures::{draw_all, lyapunov_panels, Columns, RobustSeries};
use crate::report::plot::{Panel, Series, Style};
use crate::report::OutputError;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::vehicle::Figures;
use std::path::Path;

impl Figures for RemusLoop {
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError> {
        let c = Columns::new(m, trace);
        let deg = 180.0 / std::f64::consts::PI;
        let track = Panel {
            title: "Track (x north vs y east)".into(),
            y_label: "x (m)".into(),
            series: vec![Series {
                label: "vehicle".into(),
                x: c.get("y"),
                y: c.get("x"),
                style: Style::Actual,
            }],
        };
        let with_reference = |title: &str, unit: &str, state: &str, reference: &str, filtered: &str, k: f64| Panel {
            title: title.to_string(),
            y_label: unit.to_string(),
            series: vec![
                c.series(state, c.scaled(state, k), Style::Actual),
                c.series(&format!("{state} (reference)"), c.scaled(reference, k), Style::Command),
                c.series(&format!("{state} (filtered)"), c.scaled(filtered, k), Style::Filtered),
            ],
        };
        let chains = [
            with_reference("Heading", "deg", "psi", "psi_ref", "psi_c", deg),
            with_reference("Depth", "m", "z", "z_ref", "z_c", 1.0),
            with_reference("Surge speed", "m/s", "u", "u_ref", "u_c", 1.0),
        ];
        let actuators = [
            Panel {
                title: "Rudder and stern planes".into(),
                y_label: "deg".into(),
                series: vec![
                    c.series("delta_r", c.get("delta_r_deg"), Style::Other(1)),
                    c.series("delta_s", c.get("delta_s_deg"), Style::Other(2)),
                ],
            },
            Panel {
                title: "Propeller, percent of its largest revolutions".into(),
                y_label: "%".into(),
                series: vec![c.series("n", c.get("n_pct"), Style::Actual)],
            },
        ];
        let lyap = lyapunov_panels(&c, trace, robust);
        let figs: [(&str, &str, &[Panel]); 3] = [
            ("remus100_chains.png", "Heading, depth and speed", &chains),
            ("remus100_actuators.png", "Actuators", &actuators),
            ("remus100_lyapunov.png", "Lyapunov functions", &lyap),
        ];
        draw_all(dir, &c, ("remus100_track.png", "Survey track", "y (m)", track), &figs)
    }
}
