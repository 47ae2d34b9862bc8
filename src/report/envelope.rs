//! `envelope.png`: the certified region against the states the run visited. A behavior's
//! dissipation inequality is proved on an envelope of its coefficients `sigma_j(z)`, a box
//! `|sigma_j - c_j| <= r_j` (docs/CHECKS.md); the figure draws, for each behavior with a
//! certificate, how much of each half-width the run used, `|sigma_j(z) - c_j| / r_j` at
//! every drawn row of its activations, against 1, the envelope's edge. A curve above 1 is a
//! row outside the certified region, where the robust checks say "outside the certified
//! envelope" instead of judging.

use super::figures::Columns;
use super::plot::{draw, Panel, Style};
use super::OutputError;
use crate::checks::robust::RobustCertificate;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::{Behavior, Structured};
use std::path::Path;

/// The file's name.
pub const FILE: &str = "envelope.png";

/// The most coefficients drawn per behavior: those that came nearest the edge.
const MOST: usize = 8;

/// Each coefficient's used share of its half-width at `c`'s rows where `b` is active (NaN
/// elsewhere), for the coefficients whose box is not a point: `(j, shares)`.
pub fn shares<S: Structured>(
    m: &Mission<S>,
    trace: &Trace,
    c: &Columns<S::Behavior>,
    b: S::Behavior,
    cert: &RobustCertificate,
) -> Vec<(usize, Vec<f64>)> {
    let mut out: Vec<(usize, Vec<f64>)> = (0..cert.boxes.len())
        .filter(|&j| cert.boxes[j].1 > 0.0)
        .map(|j| (j, vec![f64::NAN; c.t.len()]))
        .collect();
    let mut sigma = Vec::new();
    for (i, &k) in c.rows.iter().enumerate() {
        if c.behavior_at(i) != b {
            continue;
        }
        m.system.sigma_into(b, trace.state(k), &mut sigma);
        for (j, share) in &mut out {
            let (centre, radius) = cert.boxes[*j];
            share[i] = sigma.get(*j).map_or(f64::NAN, |s| (s - centre).abs() / radius);
        }
    }
    out
}

/// Draws [`FILE`] into `dir` for the behaviors of `m` that have a certificate in `certs`
/// (indexed by behavior) with a coefficient envelope; `None` when none has one.
pub fn draw_envelope<S: Structured>(
    dir: &Path,
    m: &Mission<S>,
    trace: &Trace,
    certs: &[Option<RobustCertificate>],
) -> Result<Option<String>, OutputError> {
    let c = Columns::new(m, trace);
    let mut panels = Vec::new();
    for &b in S::Behavior::ALL {
        let Some(cert) = certs.get(b.index()).and_then(Option::as_ref) else {
            continue;
        };
        let mut curves = shares(m, trace, &c, b, cert);
        let peak = |v: &Vec<f64>| v.iter().copied().filter(|x| x.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        curves.retain(|(_, v)| peak(v).is_finite());
        if curves.is_empty() {
            continue;
        }
        curves.sort_by(|a, b| peak(&b.1).total_cmp(&peak(&a.1)));
        let shown = curves.len().min(MOST);
        let mut series: Vec<_> = curves
            .into_iter()
            .take(MOST)
            .enumerate()
            .map(|(n, (j, v))| {
                let name = cert.sigma_names.get(j).cloned().unwrap_or_else(|| format!("sigma_{j}"));
                c.series(&name, v, Style::Other(n))
            })
            .collect();
        series.push(c.series("envelope edge", vec![1.0; c.t.len()], Style::Limit));
        panels.push(Panel {
            title: format!(
                "{}: the {shown} coefficients nearest the edge, on {}",
                b.name(),
                // the statement's words, without the rational bounds in brackets after them
                cert.envelope_statement.split(" (").next().unwrap_or_default()
            ),
            y_label: "share of the half-width".into(),
            series,
        });
    }
    if panels.is_empty() {
        return Ok(None);
    }
    draw(
        &dir.join(FILE),
        "The certified envelope against the run: each coefficient's share of its half-width",
        "time (s)",
        &panels,
        &c.marks,
    )?;
    Ok(Some(FILE.to_string()))
}
