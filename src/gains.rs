//! Gains files (`scenarios/gains/*.toml`): the gain sets a user certifies, regression-checks
//! and flies. One file may hold the AUV's gains (`[auv]`, with per-behavior overrides
//! `[auv.b1]`, `[auv.b2]`, `[auv.b3]` and the planner's dwell `[auv.planner]`) and the
//! second-order example's (`[second_order.b1]`, `[second_order.b2]`,
//! `[second_order.planner]`).
//!
//! Every number keeps the decimal text it was written with (its shortest round-trip
//! form), so that certificates hold the gains as exact rationals and hash a canonical form.

use crate::controller::auv::{AuvFilters, AuvGains};
use crate::controller::filter::{CommandFilter, FilterLimits};
use crate::controller::second_order::{B1Gains, B2Gains};
use crate::scenario::{positive, FieldError};
use serde::Deserialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

/// A command filter's fields.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFilter {
    wn: f64,
    zeta: f64,
    /// Symmetric magnitude limit on the filtered command.
    #[serde(default)]
    limit: Option<f64>,
    /// Limit on the filtered command's rate.
    #[serde(default)]
    rate: Option<f64>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAuvGains {
    k_ne: f64,
    k_d: f64,
    k_a: f64,
    k_att: [f64; 3],
    k_vel: [f64; 2],
    k_rate: [f64; 3],
    ki: [f64; 5],
    p2: [f64; 5],
    filters: RawAuvFilters,
    #[serde(default)]
    b1: Option<RawOverride>,
    #[serde(default)]
    b2: Option<RawOverride>,
    #[serde(default)]
    b3: Option<RawOverride>,
    #[serde(default)]
    planner: Option<RawPlanner>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOverride {
    k_ne: Option<f64>,
    k_d: Option<f64>,
    k_a: Option<f64>,
    k_att: Option<[f64; 3]>,
    k_vel: Option<[f64; 2]>,
    k_rate: Option<[f64; 3]>,
    ki: Option<[f64; 5]>,
    p2: Option<[f64; 5]>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlanner {
    min_dwell: f64,
    #[serde(default)]
    hysteresis: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAuvFilters {
    ne: RawFilter,
    d: RawFilter,
    a: RawFilter,
    att: [RawFilter; 3],
    vel: [RawFilter; 2],
    rate: [RawFilter; 3],
}

/// A second-order command filter's fields (Appendix A; limits of Remark 3 optional).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSoFilter {
    wn: f64,
    zeta: f64,
    #[serde(default)]
    min: Option<f64>,
    #[serde(default)]
    max: Option<f64>,
    #[serde(default)]
    rate: Option<f64>,
}

/// The second-order example's B1 gains, as written (in a gains file or a scenario).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSoB1 {
    k1: f64,
    k2: f64,
    ki: f64,
    p2: f64,
    x1c_filter: RawSoFilter,
    x2c_filter: RawSoFilter,
}

/// The second-order example's B2 gains, as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSoB2 {
    k2: f64,
    ki: f64,
    p2: f64,
    x2c_filter: RawSoFilter,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSecondOrder {
    b1: RawSoB1,
    b2: RawSoB2,
    #[serde(default)]
    planner: Option<RawPlanner>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    auv: Option<RawAuvGains>,
    #[serde(default)]
    second_order: Option<RawSecondOrder>,
}

/// The planner's switching parameters a Zeno claim needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DwellSpec {
    /// Minimum dwell (s).
    pub min_dwell: f64,
    /// Guard hysteresis.
    pub hysteresis: f64,
}

/// The AUV's gains: one set per behavior, the shared filters, and the dwell.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvGainSet {
    /// B1, B2, B3.
    pub behaviors: [AuvGains; 3],
    /// Command filters.
    pub filters: AuvFilters,
    /// The planner's dwell, if given.
    pub dwell: Option<DwellSpec>,
}

/// The second-order example's gains.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderGainSet {
    /// B1.
    pub b1: B1Gains,
    /// B2.
    pub b2: B2Gains,
    /// The planner's dwell, if given.
    pub dwell: Option<DwellSpec>,
}

/// A parsed gains file with its canonical form.
#[derive(Clone, Debug, PartialEq)]
pub struct GainSet {
    /// The AUV's gains, if the file has them.
    pub auv: Option<AuvGainSet>,
    /// The second-order example's gains, if the file has them.
    pub second_order: Option<SecondOrderGainSet>,
    /// The canonical form: the file's tables as JSON with sorted keys and every number as
    /// its shortest decimal text.
    pub canonical: Value,
}

impl GainSet {
    /// SHA-256 (hex) of the canonical form's compact JSON text.
    pub fn sha256(&self) -> String {
        sha256_hex(&self.canonical)
    }
}

/// SHA-256 (hex) of `v`'s compact JSON text (serde_json writes object keys in sorted order).
pub fn sha256_hex(v: &Value) -> String {
    let text = serde_json::to_string(v).unwrap_or_default();
    Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

/// Converts parsed TOML into the canonical JSON (numbers as decimal strings).
fn canonical(v: &toml::Value) -> Value {
    match v {
        toml::Value::Float(x) => Value::String(format!("{x}")),
        toml::Value::Integer(i) => Value::String(format!("{i}")),
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Array(a) => Value::Array(a.iter().map(canonical).collect()),
        toml::Value::Table(t) => Value::Object(t.iter().map(|(k, v)| (k.clone(), canonical(v))).collect()),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
    }
}

/// Back from the canonical JSON to TOML values (numbers parsed from their decimal text).
fn from_canonical(v: &Value) -> Result<toml::Value, String> {
    Ok(match v {
        Value::String(s) => match s.parse::<i64>() {
            Ok(i) if !s.contains('.') && !s.contains('e') => toml::Value::Integer(i),
            _ => match s.parse::<f64>() {
                Ok(x) => toml::Value::Float(x),
                Err(_) => toml::Value::String(s.clone()),
            },
        },
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Array(a) => toml::Value::Array(a.iter().map(from_canonical).collect::<Result<_, _>>()?),
        Value::Object(o) => toml::Value::Table(
            o.iter()
                .map(|(k, v)| Ok((k.clone(), from_canonical(v)?)))
                .collect::<Result<_, String>>()?,
        ),
        Value::Number(n) => toml::Value::Float(n.as_f64().ok_or("bad number")?),
        Value::Null => return Err("null in gains".into()),
    })
}

/// Parses a gains file's text.
pub fn parse(text: &str) -> Result<GainSet, FieldError> {
    let value: toml::Value = toml::from_str(text).map_err(|e| FieldError::new("(gains file)", e.message().trim().to_string()))?;
    build(&value)
}

/// Rebuilds a gain set from its canonical JSON (as a certificate stores it).
pub fn from_canonical_json(v: &Value) -> Result<GainSet, FieldError> {
    let t = from_canonical(v).map_err(|e| FieldError::new("gains", e))?;
    build(&t)
}

fn build(value: &toml::Value) -> Result<GainSet, FieldError> {
    let raw: RawFile = value
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| FieldError::new("(gains file)", e.message().trim().to_string()))?;
    let auv = raw.auv.as_ref().map(auv_set).transpose()?;
    let second_order = raw.second_order.as_ref().map(so_set).transpose()?;
    if auv.is_none() && second_order.is_none() {
        return Err(FieldError::new("(gains file)", "needs an [auv] or a [second_order] section"));
    }
    Ok(GainSet {
        auv,
        second_order,
        canonical: canonical(value),
    })
}

fn filter(field: &str, f: &RawFilter) -> Result<CommandFilter, FieldError> {
    let magnitude = match f.limit {
        Some(l) => Some((-positive(&format!("{field}.limit"), l)?, l)),
        None => None,
    };
    CommandFilter::new(f.wn, f.zeta, FilterLimits { magnitude, rate: f.rate })
        .map_err(|e| FieldError::new(format!("{field}.{}", e.field), e.reason))
}

fn dwell(field: &str, p: &Option<RawPlanner>) -> Result<Option<DwellSpec>, FieldError> {
    p.as_ref()
        .map(|p| {
            Ok(DwellSpec {
                min_dwell: positive(&format!("{field}.min_dwell"), p.min_dwell)?,
                hysteresis: crate::scenario::nonnegative(&format!("{field}.hysteresis"), p.hysteresis)?,
            })
        })
        .transpose()
}

fn auv_set(raw: &RawAuvGains) -> Result<AuvGainSet, FieldError> {
    let base = AuvGains {
        k_ne: raw.k_ne,
        k_d: raw.k_d,
        k_a: raw.k_a,
        k_att: raw.k_att,
        k_vel: raw.k_vel,
        k_rate: raw.k_rate,
        ki: raw.ki,
        p2: raw.p2,
    };
    let over = |o: &Option<RawOverride>| -> AuvGains {
        let o = o.clone().unwrap_or_default();
        AuvGains {
            k_ne: o.k_ne.unwrap_or(base.k_ne),
            k_d: o.k_d.unwrap_or(base.k_d),
            k_a: o.k_a.unwrap_or(base.k_a),
            k_att: o.k_att.unwrap_or(base.k_att),
            k_vel: o.k_vel.unwrap_or(base.k_vel),
            k_rate: o.k_rate.unwrap_or(base.k_rate),
            ki: o.ki.unwrap_or(base.ki),
            p2: o.p2.unwrap_or(base.p2),
        }
    };
    let behaviors = [over(&raw.b1), over(&raw.b2), over(&raw.b3)];
    for (b, g) in behaviors.iter().enumerate() {
        g.validate()
            .map_err(|e| FieldError::new(format!("auv.b{}.{}", b + 1, e.field), e.reason))?;
    }
    let f = &raw.filters;
    let arr = |name: &str, fs: &[RawFilter]| -> Result<Vec<CommandFilter>, FieldError> {
        fs.iter()
            .enumerate()
            .map(|(k, x)| filter(&format!("auv.filters.{name}[{k}]"), x))
            .collect()
    };
    let (att, vel, rate) = (arr("att", &f.att)?, arr("vel", &f.vel)?, arr("rate", &f.rate)?);
    Ok(AuvGainSet {
        behaviors,
        filters: AuvFilters {
            ne: filter("auv.filters.ne", &f.ne)?,
            d: filter("auv.filters.d", &f.d)?,
            a: filter("auv.filters.a", &f.a)?,
            att: [att[0], att[1], att[2]],
            vel: [vel[0], vel[1]],
            rate: [rate[0], rate[1], rate[2]],
        },
        dwell: dwell("auv.planner", &raw.planner)?,
    })
}

fn so_filter(field: &str, f: &RawSoFilter) -> Result<CommandFilter, FieldError> {
    let magnitude = match (f.min, f.max) {
        (None, None) => None,
        (Some(lo), Some(hi)) => Some((lo, hi)),
        _ => return Err(FieldError::new(format!("{field}.min"), "give both min and max, or neither")),
    };
    CommandFilter::new(f.wn, f.zeta, FilterLimits { magnitude, rate: f.rate })
        .map_err(|e| FieldError::new(format!("{field}.{}", e.field), e.reason))
}

/// Builds and checks B1's and B2's gains; `prefix` (e.g. `"second_order."`) starts every
/// field name in errors.
pub fn second_order_gains(b1: &RawSoB1, b2: &RawSoB2, prefix: &str) -> Result<(B1Gains, B2Gains), FieldError> {
    let g1 = B1Gains {
        k1: b1.k1,
        k2: b1.k2,
        ki: b1.ki,
        p2: b1.p2,
        x1c_filter: so_filter(&format!("{prefix}b1.x1c_filter"), &b1.x1c_filter)?,
        x2c_filter: so_filter(&format!("{prefix}b1.x2c_filter"), &b1.x2c_filter)?,
    };
    let g2 = B2Gains {
        k2: b2.k2,
        ki: b2.ki,
        p2: b2.p2,
        x2c_filter: so_filter(&format!("{prefix}b2.x2c_filter"), &b2.x2c_filter)?,
    };
    g1.validate()
        .map_err(|e| FieldError::new(format!("{prefix}{}", e.field), e.reason))?;
    g2.validate()
        .map_err(|e| FieldError::new(format!("{prefix}{}", e.field), e.reason))?;
    Ok((g1, g2))
}

fn so_set(raw: &RawSecondOrder) -> Result<SecondOrderGainSet, FieldError> {
    let (b1, b2) = second_order_gains(&raw.b1, &raw.b2, "second_order.")?;
    Ok(SecondOrderGainSet {
        b1,
        b2,
        dwell: dwell("second_order.planner", &raw.planner)?,
    })
}
