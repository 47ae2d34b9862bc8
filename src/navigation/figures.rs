//! The navigation figures of a run with navigation in the loop: the NEES of the error
//! state, each estimated quantity's error with its +-3 sigma envelope, each aiding sensor's NIS, and the bias estimates
//! against the true biases with their +-3 sigma envelopes.

use super::columns::QUANTITIES;
use super::sensor::SensorId;
use crate::report::figures::Columns;
use crate::report::plot::{draw, Panel, Style};
use crate::report::OutputError;
use crate::system::Behavior;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::path::Path;

/// Rows per pixel column of a figure (about 900 columns wide).
const COLUMNS: usize = 900;

/// The largest of `v` over each window of rows one pixel column wide, centred on each row:
/// a standard deviation that grows between aiding updates and falls at each (a saw-tooth
/// many times per pixel) drawn as its widest, the band the error is held to between
/// updates.
fn widest(v: &[f64]) -> Vec<f64> {
    let half = v.len().div_ceil(COLUMNS) / 2;
    (0..v.len())
        .map(|k| {
            let window = &v[k.saturating_sub(half)..(k + half + 1).min(v.len())];
            window.iter().copied().filter(|x| x.is_finite()).fold(f64::NAN, f64::max)
        })
        .collect()
}

fn envelope<B: Behavior>(c: &Columns<B>, title: &str, unit: &str, value: Vec<f64>, label: &str, sigma: &str, k: f64) -> Panel {
    let s = widest(&c.scaled(sigma, 3.0 * k));
    Panel {
        title: title.into(),
        y_label: unit.into(),
        series: vec![
            c.series(label, value, Style::Actual),
            c.series("+3 sigma (widest per pixel)", s.clone(), Style::Filtered),
            c.series("-3 sigma", s.into_iter().map(|x| -x).collect(), Style::Filtered),
        ],
    }
}

/// The error states whose NEES the trace holds (position, velocity, attitude, both biases).
const NEES_DOF: f64 = 15.0;

/// The NEES of the 15 error states at each row, its running mean, its expected value 15
/// and chi-square(15)'s 2.5 % and 97.5 % points: a consistent filter's NEES lies between
/// them at 95 % of its rows, and its running mean settles at 15 (the run's test,
/// `navigation_consistency`, holds the mean over the run).
fn nees_panel<B: Behavior>(c: &Columns<B>) -> Panel {
    let nees = c.get("nav_nees");
    let mut sum = 0.0;
    let mut rows = 0.0;
    let mean: Vec<f64> = nees
        .iter()
        .map(|&x| {
            if x.is_finite() {
                sum += x;
                rows += 1.0;
            }
            if rows > 0.0 {
                sum / rows
            } else {
                f64::NAN
            }
        })
        .collect();
    let chi = ChiSquared::new(NEES_DOF).ok();
    let point = |p: f64| chi.as_ref().map_or(f64::NAN, |x| x.inverse_cdf(p));
    let constant = |v: f64| vec![v; nees.len()];
    Panel {
        title: "NEES of the 15 error states, its running mean, and chi-square(15)'s 95 % band".into(),
        y_label: "NEES".into(),
        series: vec![
            c.series("NEES", nees.clone(), Style::Actual),
            c.series("running mean", mean, Style::Other(0)),
            c.series("expected (15)", constant(NEES_DOF), Style::Command),
            c.series("2.5 % / 97.5 %", constant(point(0.975)), Style::Limit),
            c.series("", constant(point(0.025)), Style::Limit),
        ],
    }
}

/// The most degrees of freedom of one sensor's innovation (the LBL's four ranges, the DVL's
/// four beams, and room).
const MAX_DOF: usize = 16;

/// Draws `navigation_errors.png`, `navigation_innovations.png` and
/// `navigation_biases.png` into `dir`; returns the file names.
pub fn draw_navigation<B: Behavior>(dir: &Path, c: &Columns<B>) -> Result<Vec<String>, OutputError> {
    let deg = 180.0 / std::f64::consts::PI;
    let units = ["m", "m", "m", "deg", "deg", "deg", "m/s", "m/s", "m/s", "deg/s", "deg/s", "deg/s"];
    let mut errors: Vec<Panel> = QUANTITIES
        .iter()
        .enumerate()
        .filter(|(i, _)| *i < 9)
        .map(|(i, q)| {
            let k = if (3..6).contains(&i) { deg } else { 1.0 };
            envelope(
                c,
                &format!("{q}: estimate - truth"),
                units[i],
                c.scaled(&format!("nav_err_{q}"), k),
                "error",
                &format!("nav_sigma_{q}"),
                k,
            )
        })
        .collect();
    errors.insert(0, nees_panel(c));
    let innovations: Vec<Panel> = SensorId::ALL
        .iter()
        .map(|s| {
            // an innovation whose covariance was not positive definite holds f64::MAX:
            // a gap in the curve, not the scale of the panel
            let nis = c
                .get(&format!("nav_nis_{}", s.name()))
                .into_iter()
                .map(|v| if v < 1e300 { v } else { f64::NAN })
                .collect();
            let dof = c.get(&format!("nav_dof_{}", s.name()));
            // the 95 % point of chi-square at each row's degrees of freedom: a consistent
            // filter's NIS lies under it at 95 % of its updates
            let points: Vec<f64> = (0..=MAX_DOF)
                .map(|m| match m {
                    0 => f64::NAN,
                    m => ChiSquared::new(m as f64).map_or(f64::NAN, |x| x.inverse_cdf(0.95)),
                })
                .collect();
            let bound: Vec<f64> = dof
                .iter()
                .map(|&m| {
                    if m >= 1.0 && m <= MAX_DOF as f64 {
                        points[m as usize]
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            Panel {
                title: format!(
                    "{}: NIS of the last innovation, its degrees of freedom, and chi-square's 95 % point",
                    s.name()
                ),
                y_label: "NIS".into(),
                series: vec![
                    c.series("NIS", nis, Style::Actual),
                    c.series("dof", dof, Style::Command),
                    c.series("chi-square 95 %", bound, Style::Limit),
                ],
            }
        })
        .collect();
    let biases: Vec<Panel> = ["ba_x", "ba_y", "ba_z", "bg_x", "bg_y", "bg_z"]
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let (k, unit) = if i < 3 { (1.0, "m/s^2") } else { (deg, "deg/s") };
            let truth = c.scaled(&format!("nav_{b}"), k);
            let hat = c.scaled(&format!("nav_{b}_hat"), k);
            let s = c.scaled(&format!("nav_sigma_{b}"), 3.0 * k);
            Panel {
                title: format!("{b}: estimate, truth, estimate +-3 sigma"),
                y_label: unit.into(),
                series: vec![
                    c.series("estimate", hat.clone(), Style::Actual),
                    c.series("truth", truth, Style::Other(1)),
                    c.series("+3 sigma", hat.iter().zip(&s).map(|(h, s)| h + s).collect(), Style::Band),
                    c.series("-3 sigma", hat.iter().zip(&s).map(|(h, s)| h - s).collect(), Style::Band),
                ],
            }
        })
        .collect();
    let figs: [(&str, &str, &[Panel]); 3] = [
        (
            "navigation_errors.png",
            "Navigation: NEES, estimation errors and +-3 sigma",
            &errors,
        ),
        ("navigation_innovations.png", "Navigation: normalized innovations", &innovations),
        ("navigation_biases.png", "Navigation: IMU bias estimates", &biases),
    ];
    let mut files = Vec::new();
    for (name, title, panels) in figs {
        draw(&dir.join(name), title, "time (s)", panels, &c.marks)?;
        files.push(name.to_string());
    }
    c.all_found(&files.join(", "))?;
    Ok(files)
}
