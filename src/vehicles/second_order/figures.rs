//! Figs 2.1-2.3 of the second-order example.

use crate::report::figures::RobustSeries;
use crate::report::figures::{log10_or_gap, Columns};
use crate::report::plot::{draw, Panel, Style};
use crate::report::OutputError;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::vehicle::Figures;
use crate::vehicles::second_order::closed_loop::SecondOrderBehavior;
use std::path::Path;

impl Figures for super::closed_loop::SecondOrderLoop {
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, _robust: &RobustSeries) -> Result<Vec<String>, OutputError> {
        let c = Columns::new(m, trace);
        let b1 = SecondOrderBehavior::B1;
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
            .enumerate()
            .map(|(k, (v1, v2))| if c.is(k, SecondOrderBehavior::B1) { *v1 } else { v2 })
            .collect();
        let err_norm: Vec<f64> = c
            .get("x1b")
            .iter()
            .zip(c.get("x2b"))
            .enumerate()
            .map(|(k, (e1, e2))| {
                if c.is(k, SecondOrderBehavior::B1) {
                    libm::hypot(*e1, e2)
                } else {
                    e2.abs()
                }
            })
            .collect();
        let fig3 = [
            Panel {
                title: "Lyapunov function of the active behavior (log10)".into(),
                y_label: "log10 V".into(),
                series: vec![c.series(
                    "V (active behavior)",
                    active_v.into_iter().map(log10_or_gap).collect(),
                    Style::Actual,
                )],
            },
            Panel {
                title: "Tracking-error norm ||[x1b, x2b]|| (|x2b| in B2) (log10)".into(),
                y_label: "log10 norm".into(),
                series: vec![c.series("||[x1b, x2b]||", err_norm.into_iter().map(log10_or_gap).collect(), Style::Other(1))],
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
        c.all_found(&files.join(", "))?;
        Ok(files)
    }
}

impl crate::outcome::judge::Metrics for super::closed_loop::SecondOrderLoop {}
impl crate::vehicle::OwnChecks for super::closed_loop::SecondOrderLoop {}
