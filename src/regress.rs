//! Regression check of a gain change: certify both gain sets, run a scenario set with each,
//! and compare claim by claim and metric by metric.

use crate::certify::{certify_gains, Certificate, Gains, Verdict};
use crate::registry::Registry;
use crate::scenario::Files;
use crate::vehicle::scenario::run_scenario;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How much worse a metric may get before it counts as a regression. The absolute floors
/// default to 2 cm and 0.5 deg, well under the accuracy the dissertation reports from the
/// field (about 5 cm in depth, 4 deg in roll, 2 deg in pitch): smaller changes are not a
/// regression a vehicle would show.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Thresholds {
    /// Allowed relative increase (0.25 = 25 %).
    pub relative: f64,
    /// Allowed absolute increase in metres.
    pub metres: f64,
    /// Allowed absolute increase in degrees.
    pub degrees: f64,
    /// Allowed increase of time in thruster saturation (s).
    pub saturation_seconds: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            relative: 0.25,
            metres: 0.02,
            degrees: 0.5,
            saturation_seconds: 0.5,
        }
    }
}

/// One claim side by side.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClaimRow {
    /// Claim id.
    pub id: String,
    /// Baseline verdict and rate (for rate claims).
    pub baseline: (Verdict, Option<f64>),
    /// Candidate verdict and rate.
    pub candidate: (Verdict, Option<f64>),
    /// Proved before, not proved now.
    pub lost: bool,
}

/// One metric of one scenario side by side.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricRow {
    /// Scenario file.
    pub scenario: String,
    /// Metric name.
    pub metric: String,
    /// Baseline value.
    pub baseline: f64,
    /// Candidate value.
    pub candidate: f64,
    /// Worse than the thresholds allow.
    pub regressed: bool,
}

/// A scenario that could not be compared, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Uncompared {
    /// Scenario file.
    pub scenario: String,
    /// Which gains it could not be run with, and the error.
    pub error: String,
}

/// The whole comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Regression {
    /// Claims.
    pub claims: Vec<ClaimRow>,
    /// Metrics.
    pub metrics: Vec<MetricRow>,
    /// Scenarios that could not be run with one of the gain sets (the others are compared).
    pub uncompared: Vec<Uncompared>,
    /// Thresholds used.
    pub thresholds: Thresholds,
    /// Whether anything regressed (a claim lost or a metric past its threshold).
    pub regressed: bool,
}

/// Compares two certificates claim by claim, with the verdicts and rates the kernel
/// verifies (not the ones the files record).
pub fn compare_claims(registry: &Registry, a: &Certificate, b: &Certificate) -> Vec<ClaimRow> {
    let verified = |c: &Certificate| {
        registry
            .check(c, None)
            .claims
            .into_iter()
            .map(|x| {
                (
                    x.id.to_string(),
                    (x.outcome.verdict, x.outcome.rate.as_ref().map(crate::kernel::rational::to_f64)),
                )
            })
            .collect::<Vec<_>>()
    };
    let (va, vb) = (verified(a), verified(b));
    va.into_iter()
        .map(|(id, base)| {
            let cand = vb.iter().find(|(i, _)| *i == id).map_or((Verdict::Undecided, None), |(_, v)| *v);
            ClaimRow {
                lost: base.0 == Verdict::Proved && cand.0 != Verdict::Proved,
                id,
                baseline: base,
                candidate: cand,
            }
        })
        .collect()
}

/// Why a regression check could not run.
#[derive(Debug, thiserror::Error)]
pub enum RegressError {
    /// A gains file is unreadable or wrong.
    #[error(transparent)]
    Gains(#[from] crate::certify::CertifyError),
    /// A file or folder could not be read.
    #[error("{path}: {reason}")]
    File {
        /// The file or folder.
        path: String,
        /// Why.
        reason: String,
    },
    /// A scenario is wrong.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// A run could not be made.
    #[error(transparent)]
    Run(#[from] crate::run::RunError),
    /// The folder holds no scenario of a vehicle the gains are for.
    #[error("{folder}: no scenario of {vehicles} (a .toml file with example = one of them that flies a gains file) to run")]
    NoScenarios {
        /// The folder.
        folder: String,
        /// The vehicles the gains have tables for.
        vehicles: String,
    },
}

fn file_error(path: &Path, e: impl std::fmt::Display) -> RegressError {
    RegressError::File {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The vehicles of `registry` that fly a gains file and have a table in
/// `g`, by their scenarios' `example`.
pub fn vehicles_of(registry: &Registry, g: &Gains) -> Vec<&'static str> {
    registry
        .vehicles()
        .iter()
        .filter(|v| v.flies_gains_file())
        .filter(|v| {
            v.derivations()
                .iter()
                .any(|d| g.systems.iter().any(|s| s.system.as_str() == d.system()))
        })
        .map(|v| v.example())
        .collect()
}

/// The scenario files in `dir` of the vehicles `examples` (their `example` is one of
/// them); an error when there are none, since a regression check over no scenario says
/// nothing.
pub fn vehicle_scenarios(dir: &Path, examples: &[&str]) -> Result<Vec<PathBuf>, RegressError> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| file_error(dir, e))? {
        let p = entry.map_err(|e| file_error(dir, e))?.path();
        if p.extension().is_some_and(|x| x == "toml") {
            // a file that does not read as TOML is taken too: its run then names the error
            // and its line, and the other scenarios are still compared
            let ours = crate::input::read_text(&p)
                .ok()
                .and_then(|text| toml::from_str::<toml::Table>(&text).ok())
                .is_none_or(|t| t.get("example").and_then(|v| v.as_str()).is_some_and(|e| examples.contains(&e)));
            if ours {
                out.push(p);
            }
        }
    }
    if out.is_empty() {
        return Err(RegressError::NoScenarios {
            folder: dir.display().to_string(),
            vehicles: if examples.is_empty() {
                "no vehicle".into()
            } else {
                examples.join(", ")
            },
        });
    }
    out.sort();
    Ok(out)
}

/// The unit of a scenario metric, which sets how much worse it may get.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Unit {
    Count,
    Metres,
    Degrees,
    Seconds,
}

/// The text of `scenario` flying the gains file at `path`: its top-level `gains = ...` line
/// rewritten in place, so that an error in the file keeps its line number (or, where the
/// key is written otherwise, the whole file rewritten with it).
fn with_gains(scenario: &Path, text: &str, path: &str) -> Result<String, RegressError> {
    let value = toml::Value::String(path.to_string()).to_string();
    let mut top = true;
    let mut out = Vec::new();
    let mut done = false;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        top &= !trimmed.starts_with('[');
        let key = trimmed.split('=').next().unwrap_or_default().trim();
        if top && !done && key == "gains" && trimmed.contains('=') {
            out.push(format!("gains = {value}\n"));
            done = true;
        } else {
            out.push(line.to_string());
        }
    }
    if done {
        return Ok(out.concat());
    }
    let mut table: toml::Table = toml::from_str(text).map_err(|e| file_error(scenario, e.message().trim()))?;
    table.insert("gains".into(), toml::Value::String(path.to_string()));
    toml::to_string(&table).map_err(|e| file_error(scenario, e))
}

/// Scenario metrics: failed checks, largest tracking errors, time in saturation.
fn metrics(registry: &Registry, scenario: &Path, gains_path: &Path) -> Result<Vec<(String, f64, Unit)>, RegressError> {
    let text = crate::input::read_text(scenario).map_err(|e| file_error(scenario, e))?;
    let abs = std::fs::canonicalize(gains_path).map_err(|e| file_error(gains_path, e))?;
    let text = with_gains(scenario, &text, &abs.display().to_string())?;
    let dir = scenario.parent().unwrap_or(Path::new("."));
    let file = scenario.display().to_string();
    let scn = registry.parse_scenario(&text, &file, Files::Folder(dir))?;
    let r = run_scenario(&scn, &file, &[], None)?;
    let mut out = vec![(
        "failed checks".to_string(),
        r.checks.iter().filter(|c| c.fails()).count() as f64,
        Unit::Count,
    )];
    if let Some(m) = &r.mission {
        let signals: std::collections::BTreeSet<&crate::outcome::Signal> = m.tracking.values().flat_map(|s| s.keys()).collect();
        for signal in signals {
            let unit = match signal.unit() {
                "deg" => Unit::Degrees,
                _ => Unit::Metres,
            };
            let worst = m
                .tracking
                .values()
                .filter_map(|s| s.get(signal))
                .map(|e| e.max)
                .fold(f64::NAN, f64::max);
            if worst.is_finite() {
                out.push((format!("max {signal}"), worst, unit));
            }
        }
        out.push(("saturated seconds".into(), m.saturated_seconds, Unit::Seconds));
    }
    Ok(out)
}

/// Certifies both gain files and runs every scenario in `scenarios` of the vehicles of
/// `registry` the baseline has tables for, with each; `progress` hears of each scenario
/// before it runs (its number from 1, the count, its name). A scenario that cannot be run
/// with one of the gain sets is listed with its error and the others are compared.
pub fn regress(
    registry: &Registry,
    baseline: &Path,
    candidate: &Path,
    scenarios: &Path,
    t: Thresholds,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Regression, RegressError> {
    regress_with(registry, (baseline, candidate), None, scenarios, t, progress)
}

/// [`regress`], with the vehicle file at `vehicle` written into both gain sets' saturation
/// margins ([`crate::certify::with_vehicle`]) when given, so that the margins are compared
/// claim by claim too: a margin proved with the baseline and not with the candidate is a
/// lost claim.
pub fn regress_with(
    registry: &Registry,
    (baseline, candidate): (&Path, &Path),
    vehicle: Option<&Path>,
    scenarios: &Path,
    t: Thresholds,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Regression, RegressError> {
    let read = |path: &Path| -> Result<Gains, RegressError> {
        let g = registry.read_gains(path)?;
        Ok(match vehicle {
            Some(v) => registry.with_vehicle(&g, v)?,
            None => g,
        })
    };
    let (ga, gb) = (read(baseline)?, read(candidate)?);
    let claims = compare_claims(registry, &certify_gains(&ga), &certify_gains(&gb));
    let mut rows = Vec::new();
    let mut uncompared = Vec::new();
    let files = vehicle_scenarios(scenarios, &vehicles_of(registry, &ga))?;
    for (k, s) in files.iter().enumerate() {
        let scenario = s.file_name().map(|f| f.to_string_lossy().to_string()).unwrap_or_default();
        progress(k + 1, files.len(), &scenario);
        let (ma, mb) = match (metrics(registry, s, baseline), metrics(registry, s, candidate)) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) => {
                uncompared.push(Uncompared {
                    scenario,
                    error: format!("with the baseline gains: {e}"),
                });
                continue;
            }
            (_, Err(e)) => {
                uncompared.push(Uncompared {
                    scenario,
                    error: format!("with the candidate gains: {e}"),
                });
                continue;
            }
        };
        for ((name, a, unit), (_, b, _)) in ma.into_iter().zip(mb) {
            let regressed = match unit {
                Unit::Count => b > a,
                Unit::Seconds => b > a + t.saturation_seconds,
                Unit::Metres => b > a * (1.0 + t.relative) + t.metres,
                Unit::Degrees => b > a * (1.0 + t.relative) + t.degrees,
            };
            rows.push(MetricRow {
                scenario: scenario.clone(),
                metric: name,
                baseline: a,
                candidate: b,
                regressed,
            });
        }
    }
    let regressed = claims.iter().any(|c| c.lost) || rows.iter().any(|r| r.regressed);
    Ok(Regression {
        claims,
        metrics: rows,
        uncompared,
        thresholds: t,
        regressed,
    })
}

/// `b - a`, and relative to `a` where `a` is not 0.
fn delta(a: f64, b: f64) -> String {
    if a == 0.0 {
        format!("{:+.4}", b - a)
    } else {
        format!("{:+.4} ({:+.1} %)", b - a, 100.0 * (b - a) / a.abs())
    }
}

impl Regression {
    /// The side-by-side Markdown table: each row's change, changed rows marked.
    pub fn markdown(&self) -> String {
        let v = |x: &(Verdict, Option<f64>)| match x.1 {
            Some(a) => format!("{:?} (rate {a:.6})", x.0),
            None => format!("{:?}", x.0),
        };
        let mut s = String::from("| claim | baseline | candidate | change | |\n|---|---|---|---|---|\n");
        for c in &self.claims {
            let change = match (c.baseline.1, c.candidate.1) {
                (Some(a), Some(b)) if a != b => delta(a, b),
                _ if c.baseline.0 != c.candidate.0 => "verdict".into(),
                _ => String::new(),
            };
            let mark = if c.lost {
                "**LOST**"
            } else if change.is_empty() {
                ""
            } else {
                "changed"
            };
            s += &format!("| {} | {} | {} | {change} | {mark} |\n", c.id, v(&c.baseline), v(&c.candidate));
        }
        s += "\n| scenario | metric | baseline | candidate | change | |\n|---|---|---|---|---|---|\n";
        for m in &self.metrics {
            let change = if m.baseline == m.candidate {
                String::new()
            } else {
                delta(m.baseline, m.candidate)
            };
            let mark = if m.regressed {
                "**REGRESSED**"
            } else if change.is_empty() {
                ""
            } else {
                "changed"
            };
            s += &format!(
                "| {} | {} | {:.4} | {:.4} | {change} | {mark} |\n",
                m.scenario, m.metric, m.baseline, m.candidate
            );
        }
        for u in &self.uncompared {
            s += &format!("\n**NOT COMPARED** {}: {}\n", u.scenario, u.error);
        }
        s += &format!(
            "\nThresholds: +{:.0} % relative plus {} m / {} deg; saturation +{} s; any newly failed check.\n\n**{}**\n",
            100.0 * self.thresholds.relative,
            self.thresholds.metres,
            self.thresholds.degrees,
            self.thresholds.saturation_seconds,
            match (self.regressed, self.uncompared.len()) {
                (true, _) => "REGRESSION".to_string(),
                (false, 0) => "no regression".to_string(),
                (false, n) => format!("no regression among what was compared; {n} scenario(s) NOT COMPARED"),
            }
        );
        s
    }
}
