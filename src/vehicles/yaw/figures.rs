//! The yaw study's figure: CFBS approaches BS as the filters' natural frequency grows.

use crate::report::plot::{draw_labelled, Panel, Series, Style};
use crate::report::OutputError;
use std::path::Path;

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
pub fn figures(dir: &Path, curves: &[YawCurve], max_diff: &[f64], slope: f64, intercept: f64) -> Result<Vec<String>, OutputError> {
    let lw: Vec<f64> = curves.iter().map(|c| libm::log10(c.wn)).collect();
    let ld: Vec<f64> = max_diff.iter().map(|&d| libm::log10(d)).collect();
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
                    label: format!("fit, slope {slope:.3}"),
                    x: lw.clone(),
                    y: fit,
                    style: Style::Command,
                },
                Series {
                    label: format!("measured ({} runs)", curves.len()),
                    x: lw,
                    y: ld,
                    style: Style::Points(1),
                },
            ],
        },
    ];
    let name = "yaw_bs_vs_cfbs.png";
    draw_labelled(
        &dir.join(name),
        "Yaw control: CFBS approaches BS as 1/wn (sec. 1.2.1)",
        &[("time (s)", &panels[0]), ("log10 wn (wn in rad/s)", &panels[1])],
        &[],
    )?;
    Ok(vec![name.to_string()])
}
