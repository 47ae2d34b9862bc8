//! The claims certified for a gain set, how each is found and how each is re-verified.
//! [`all`] builds them (using the solver where needed); [`verify`] re-derives everything
//! from the gains and the claim's exact data, with no solver.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use super::rates::{self, Envelope};
use super::{Claim, Verdict};
use crate::controller::structure::{self, ErrorStructure};
use crate::exact::{self, QMatrix, Q};
use crate::gains::GainSet;
use num_traits::{One, Signed, Zero};
use serde_json::{json, Value};

const INNER: [&str; 5] = ["u", "w", "p", "q", "r"];

/// Every claim id a gain set gets, in order.
pub fn all_ids(g: &GainSet) -> Vec<String> {
    let mut ids = Vec::new();
    if g.second_order.is_some() {
        for b in ["B1", "B2"] {
            ids.push(format!("second_order/{b}/structure"));
            ids.push(format!("second_order/{b}/integral-rate"));
            ids.push(format!("second_order/{b}/error-rate"));
        }
        ids.push("second_order/switching".into());
        ids.push("second_order/zeno".into());
    }
    if g.auv.is_some() {
        for b in ["B1", "B2", "B3"] {
            ids.push(format!("auv/{b}/structure"));
            for k in INNER {
                ids.push(format!("auv/{b}/integral-rate/{k}"));
            }
            ids.push(format!("auv/{b}/error-rate"));
        }
        ids.push("auv/switching".into());
        ids.push("auv/zeno".into());
    }
    ids
}

fn s(q: &Q) -> Value {
    Value::String(exact::to_string(q))
}

fn matrix_json(m: &QMatrix) -> Value {
    Value::Array(m.iter().map(|r| Value::Array(r.iter().map(s).collect())).collect())
}

fn sparse_json(m: &QMatrix) -> Value {
    let mut out = Vec::new();
    for (i, r) in m.iter().enumerate() {
        for (j, x) in r.iter().enumerate() {
            if !x.is_zero() {
                out.push(json!([i, j, exact::to_string(x)]));
            }
        }
    }
    Value::Array(out)
}

fn parse_matrix(v: &Value) -> Option<QMatrix> {
    v.as_array()?
        .iter()
        .map(|r| r.as_array()?.iter().map(|x| exact::parse(x.as_str()?)).collect())
        .collect()
}

fn parse_q(v: &Value) -> Option<Q> {
    exact::parse(v.as_str()?)
}

/// The structure of behavior `b` of `example` from the gains.
fn structure_of(g: &GainSet, example: &str, b: usize) -> Option<ErrorStructure> {
    match example {
        "second_order" => {
            let so = g.second_order.as_ref()?;
            Some(if b == 0 {
                structure::second_order_b1(&so.b1)
            } else {
                structure::second_order_b2(&so.b2)
            })
        }
        _ => {
            let a = g.auv.as_ref()?;
            let gb = &a.behaviors[b];
            Some(if b == 1 {
                structure::auv_depth(gb)
            } else {
                structure::auv_trajectory(gb, b == 2)
            })
        }
    }
}

fn structure_json(st: &ErrorStructure) -> Value {
    json!({
        "coordinates": st.names,
        "p": st.p.iter().map(s).collect::<Vec<_>>(),
        "k": st.k.iter().map(s).collect::<Vec<_>>(),
        "s0": sparse_json(&st.constant),
        "sigma": st.sigma.iter().map(|(n, m)| json!({"name": n, "s": sparse_json(m)})).collect::<Vec<_>>(),
    })
}

/// `P S + S^T P` for diagonal `P`.
fn skew_defect(p: &[Q], m: &QMatrix) -> Option<(usize, usize)> {
    let n = p.len();
    for i in 0..n {
        for j in 0..n {
            if !(&p[i] * &m[i][j] + &p[j] * &m[j][i]).is_zero() {
                return Some((i, j));
            }
        }
    }
    None
}

fn verify_structure(st: &ErrorStructure, data: &Value) -> Result<String, String> {
    if *data != structure_json(st) {
        return Err("the structure in the certificate does not match the one the gains give".into());
    }
    if let Some(i) = st.p.iter().position(|x| !x.is_positive()) {
        return Err(format!("P entry {} is not positive", st.names[i]));
    }
    if let Some(i) = st.k.iter().position(|x| x.is_negative()) {
        return Err(format!("K entry {} is negative", st.names[i]));
    }
    if let Some((i, j)) = skew_defect(&st.p, &st.constant) {
        return Err(format!("P S0 + S0^T P is not 0 at ({}, {})", st.names[i], st.names[j]));
    }
    for (name, m) in &st.sigma {
        if let Some((i, j)) = skew_defect(&st.p, m) {
            return Err(format!("P S_{name} + S_{name}^T P is not 0 at ({}, {})", st.names[i], st.names[j]));
        }
    }
    Ok(format!(
        "exact: P > 0 diagonal, K >= 0, P S_j + S_j^T P = 0 for S_0 and all {} coefficient matrices, so V' = -nu^T P K nu <= 0 for every sigma",
        st.sigma.len()
    ))
}

/// `[[0, 1], [-Ki, -K]]` of an integral loop.
fn loop_matrix(ki: f64, k: f64) -> QMatrix {
    vec![vec![Q::zero(), Q::one()], vec![-exact::from_f64(ki), -exact::from_f64(k)]]
}

/// The matrix of a rate claim, from the gains.
fn rate_matrix(g: &GainSet, id: &str) -> Option<QMatrix> {
    let parts: Vec<&str> = id.split('/').collect();
    let b = parts.get(1)?.strip_prefix('B')?.parse::<usize>().ok()? - 1;
    match (parts[0], parts.get(2).copied()) {
        ("second_order", Some("integral-rate")) => {
            let so = g.second_order.as_ref()?;
            Some(if b == 0 {
                loop_matrix(so.b1.ki, so.b1.k2)
            } else {
                loop_matrix(so.b2.ki, so.b2.k2)
            })
        }
        ("second_order", Some("error-rate")) => {
            let st = structure_of(g, "second_order", b)?;
            let mut a = st.constant.clone();
            for (i, row) in a.iter_mut().enumerate() {
                row[i] -= &st.k[i];
            }
            Some(a)
        }
        ("auv", Some("integral-rate")) => {
            let a = g.auv.as_ref()?;
            let k = INNER.iter().position(|x| Some(*x) == parts.get(3).copied())?;
            let gb = &a.behaviors[b];
            let kk = if k < 2 { gb.k_vel[k] } else { gb.k_rate[k - 2] };
            Some(loop_matrix(gb.ki[k], kk))
        }
        _ => None,
    }
}

fn f64_matrix(m: &QMatrix) -> Vec<Vec<f64>> {
    m.iter().map(|r| r.iter().map(exact::to_f64).collect()).collect()
}

fn rate_claim(g: &GainSet, id: &str, statement: String) -> Claim {
    let Some(a) = rate_matrix(g, id) else {
        return undecided(id, "integral-rate", statement, "no matrix for this claim");
    };
    let kind = if id.contains("integral") { "integral-rate" } else { "error-rate" };
    match rates::search(&f64_matrix(&a)) {
        None => undecided(id, kind, statement, "the matrix is not Hurwitz: no positive rate"),
        Some(r) => {
            let data = json!({"a": matrix_json(&a), "alpha": s(&r.alpha), "p": matrix_json(&r.p), "spectral_abscissa": r.abscissa});
            let solver = json!({"solver": "clarabel", "solves": r.solves, "seconds": r.seconds});
            verified(g, id, kind, statement, data, solver)
        }
    }
}

/// A claim with its data, its verdict given by the same exact [`verify`] that `check` runs.
fn verified(g: &GainSet, id: &str, kind: &str, statement: String, data: Value, solver: Value) -> Claim {
    let mut c = Claim {
        id: id.into(),
        kind: kind.into(),
        statement,
        data,
        verdict: Verdict::Undecided,
        detail: String::new(),
        solver,
    };
    (c.verdict, c.detail) = verify(g, &c);
    c
}

fn undecided(id: &str, kind: &str, statement: String, why: &str) -> Claim {
    Claim {
        id: id.into(),
        kind: kind.into(),
        statement,
        data: Value::Null,
        verdict: Verdict::Undecided,
        detail: why.into(),
        solver: Value::Null,
    }
}

/// Rational bounds for the AUV envelope: |roll|, |pitch| <= 60 deg, |body velocity| <= 1 m/s.
/// `sin 60 = sqrt(3)/2 <= 8661/10000`, `tan 60 = sqrt(3) <= 17321/10000`, `cos 60 = 1/2`.
fn auv_envelope(st: &ErrorStructure) -> Envelope {
    let q = |t: &str| exact::parse(t).expect("literal");
    let (sin_max, tan_max) = (q("8661/10000"), q("17321/10000"));
    let half = q("1/2");
    let interval = |lo: Q, hi: Q| ((&lo + &hi) / Q::from_integer(2.into()), (&hi - &lo) / Q::from_integer(2.into()));
    let sym = |r: Q| (Q::zero(), r);
    let boxes = st
        .sigma
        .iter()
        .map(|(name, _)| match name.as_str() {
            // |C g| <= |(Xv, Yv)| |g| <= |v| <= 1
            "Cg_n" | "Cg_e" => sym(Q::one()),
            "A_1" | "A_2" | "B_1" | "B_2" => sym(Q::one()),
            "A_3" => sym(sin_max.clone()),
            "B_3" | "ctheta_cphi" => interval(&half * &half, Q::one()),
            "Omega_11" => (Q::one(), Q::zero()),
            "Omega_21" | "Omega_31" => (Q::zero(), Q::zero()),
            "Omega_12" => sym(&sin_max * &tan_max),
            "Omega_13" => sym(tan_max.clone()),
            "Omega_22" => interval(half.clone(), Q::one()),
            "Omega_23" => sym(sin_max.clone()),
            "Omega_32" => sym(Q::from_integer(2.into()) * &sin_max),
            "Omega_33" => interval(half.clone(), Q::from_integer(2.into())),
            other => unreachable!("unknown coefficient {other}"),
        })
        .collect();
    Envelope {
        boxes,
        statement: "|roll|, |pitch| <= 60 deg, |body velocity| <= 1 m/s (sin 60 <= 8661/10000, tan 60 <= 17321/10000)".into(),
    }
}

fn robust_claim(g: &GainSet, id: &str, b: usize) -> Claim {
    let st = structure_of(g, "auv", b).expect("auv gains");
    let env = auv_envelope(&st);
    let statement = format!(
        "the whole compensated-error system of B{} (with its integral errors) decays exponentially at rate alpha on the envelope {}: V~ = nu^T P~ nu, P~ = P + eps E, V~' <= -2 alpha V~",
        b + 1,
        env.statement
    );
    let start = std::time::Instant::now();
    match rates::search_robust(&st, &env) {
        None => undecided(
            id,
            "error-rate",
            statement,
            "no positive rate found with P~ = P + eps E on this envelope",
        ),
        Some((alpha, eps, tau)) => {
            let data = json!({"alpha": s(&alpha), "eps": s(&eps), "tau": s(&tau),
                "envelope": env.boxes.iter().zip(&st.sigma).map(|((c, r), (n, _))| json!({"coefficient": n, "centre": s(c), "radius": s(r)})).collect::<Vec<_>>()});
            let solver =
                json!({"search": "bisection on the largest eigenvalue over a grid of eps, tau", "seconds": start.elapsed().as_secs_f64()});
            verified(g, id, "error-rate", statement, data, solver)
        }
    }
}

/// The integral-error weights `p2k Kik` of each AUV behavior.
fn auv_weights(g: &GainSet) -> Vec<Vec<Q>> {
    g.auv.as_ref().map_or(Vec::new(), |a| {
        a.behaviors
            .iter()
            .map(|b| (0..5).map(|k| exact::from_f64(b.p2[k]) * exact::from_f64(b.ki[k])).collect())
            .collect()
    })
}

fn switching_claim(g: &GainSet, example: &str, structures_proved: bool) -> Claim {
    let id = format!("{example}/switching");
    let (verdict, detail, data) = switching_verdict(g, example, structures_proved);
    let statement =
        "V_i at successive starts of each behavior i is non-increasing (Theorems 2 and 4), given the reset at every start".to_string();
    Claim {
        id,
        kind: "switching".into(),
        statement,
        data,
        verdict,
        detail,
        solver: Value::Null,
    }
}

fn switching_verdict(g: &GainSet, example: &str, structures_proved: bool) -> (Verdict, String, Value) {
    if !structures_proved {
        return (
            Verdict::Undecided,
            "a behavior's structure claim is not proved, so V_i' <= 0 is not established".into(),
            Value::Null,
        );
    }
    if example == "second_order" {
        let so = g.second_order.as_ref().expect("second-order gains");
        let w = [
            exact::from_f64(so.b1.ki) * exact::from_f64(so.b1.p2),
            exact::from_f64(so.b2.ki) * exact::from_f64(so.b2.p2),
        ];
        let data = json!({"weights": w.iter().map(s).collect::<Vec<_>>()});
        return (
            Verdict::Proved,
            "one shared integrator: after the reset V_i = 1/2 w_i e^2 with w_i > 0; V_i >= 1/2 w_i e^2 and V_i' <= 0 keep |e| non-increasing in every behavior, so each V_i(start) is non-increasing".into(),
            data,
        );
    }
    let w = auv_weights(g);
    let data = json!({"weights": w.iter().map(|r| r.iter().map(s).collect::<Vec<_>>()).collect::<Vec<_>>()});
    if w.windows(2).all(|p| p[0] == p[1]) {
        (
            Verdict::Proved,
            "the integral-error weights p2k Kik agree exactly across B1, B2, B3: after the reset every V_i equals the same 1/2 sum_k w_k e_k^2, and V_i' <= 0 in between".into(),
            data,
        )
    } else {
        let diff: Vec<String> = (0..5)
            .filter(|&k| w.iter().any(|r| r[k] != w[0][k]))
            .map(|k| {
                format!(
                    "e_{}: {}",
                    INNER[k],
                    w.iter().map(|r| exact::to_string(&r[k])).collect::<Vec<_>>().join(" / ")
                )
            })
            .collect();
        (
            Verdict::Undecided,
            format!(
                "the integral-error weights p2k Kik differ between behaviors ({}); V at the starts of one behavior can then rise after another ran. The average-dwell-time fallback needs a common quadratic V over the behaviors' different error coordinates, which cfbs does not construct",
                diff.join("; ")
            ),
            data,
        )
    }
}

fn zeno_claim(g: &GainSet, example: &str, switching: &Verdict) -> Claim {
    let id = format!("{example}/zeno");
    let dwell = match example {
        "second_order" => g.second_order.as_ref().and_then(|x| x.dwell),
        _ => g.auv.as_ref().and_then(|x| x.dwell),
    };
    let statement = "with the planner's minimum dwell tau_d, any window of length T holds at most 1 + T/tau_d switches (no Zeno behavior), and tau_d meets the switching claim's dwell bound".to_string();
    let Some(d) = dwell else {
        return undecided(
            &id,
            "zeno",
            statement,
            &format!("no [{example}.planner] min_dwell in the gains file"),
        );
    };
    let tau = exact::from_f64(d.min_dwell);
    let data = json!({"min_dwell": s(&tau), "hysteresis": s(&exact::from_f64(d.hysteresis))});
    let (verdict, detail) = zeno_verdict(&tau, switching);
    Claim {
        id,
        kind: "zeno".into(),
        statement,
        data,
        verdict,
        detail,
        solver: Value::Null,
    }
}

fn zeno_verdict(tau: &Q, switching: &Verdict) -> (Verdict, String) {
    if !tau.is_positive() {
        return (Verdict::Undecided, "the minimum dwell is not positive".into());
    }
    match switching {
        Verdict::Proved => (
            Verdict::Proved,
            format!("tau_d = {} > 0: switches are at least tau_d apart, so at most 1 + T/tau_d in any window T; the switching claim holds for every switching signal (mu = 1), so any tau_d > 0 meets it", exact::to_string(tau)),
        ),
        _ => (Verdict::Undecided, "the switching claim is not proved, so there is no dwell bound to meet".into()),
    }
}

/// Every claim about `g`.
pub fn all(g: &GainSet) -> Vec<Claim> {
    let mut out = Vec::new();
    if g.second_order.is_some() {
        let mut proved = true;
        for (b, name) in ["B1", "B2"].iter().enumerate() {
            let st = structure_of(g, "second_order", b).expect("second-order gains");
            let c = structure_claim(&st, &format!("second_order/{name}/structure"), name);
            proved &= c.verdict == Verdict::Proved;
            out.push(c);
            out.push(rate_claim(
                g,
                &format!("second_order/{name}/integral-rate"),
                format!("the integral loop [[0, 1], [-Ki, -K2]] of {name} decays at rate alpha: V = q^T P q, V' <= -2 alpha V"),
            ));
            out.push(rate_claim(
                g,
                &format!("second_order/{name}/error-rate"),
                format!("the whole compensated-error system of {name} decays at rate alpha: V = nu^T P nu, V' <= -2 alpha V"),
            ));
        }
        let sw = switching_claim(g, "second_order", proved);
        let z = zeno_claim(g, "second_order", &sw.verdict);
        out.push(sw);
        out.push(z);
    }
    if g.auv.is_some() {
        let mut proved = true;
        for (b, name) in ["B1", "B2", "B3"].iter().enumerate() {
            let st = structure_of(g, "auv", b).expect("auv gains");
            let c = structure_claim(&st, &format!("auv/{name}/structure"), name);
            proved &= c.verdict == Verdict::Proved;
            out.push(c);
            for k in INNER {
                out.push(rate_claim(
                    g,
                    &format!("auv/{name}/integral-rate/{k}"),
                    format!("the integral loop of {k} in {name}, [[0, 1], [-Ki{k}, -K{k}]], decays at rate alpha: V = q^T P q, V' <= -2 alpha V"),
                ));
            }
            out.push(robust_claim(g, &format!("auv/{name}/error-rate"), b));
        }
        let sw = switching_claim(g, "auv", proved);
        let z = zeno_claim(g, "auv", &sw.verdict);
        out.push(sw);
        out.push(z);
    }
    out
}

fn structure_claim(st: &ErrorStructure, id: &str, name: &str) -> Claim {
    let statement = format!(
        "{name}'s compensated errors obey nu' = (-K + S(sigma)) nu with S linear in {} state-dependent coefficients, and P S(sigma) + S(sigma)^T P = 0 for every sigma, so V = 1/2 nu^T P nu has V' = -nu^T P K nu <= 0 (Theorems 1, 3)",
        st.sigma.len()
    );
    let data = structure_json(st);
    let (verdict, detail) = match verify_structure(st, &data) {
        Ok(d) => (Verdict::Proved, d),
        Err(e) => (Verdict::Undecided, e),
    };
    Claim {
        id: id.into(),
        kind: "structure".into(),
        statement,
        data,
        verdict,
        detail,
        solver: Value::Null,
    }
}

/// Re-verifies one claim exactly from the gains and its data.
pub fn verify(g: &GainSet, c: &Claim) -> (Verdict, String) {
    verify_inner(g, c).unwrap_or_else(|e| (Verdict::Undecided, e))
}

fn structures_proved(g: &GainSet, example: &str) -> bool {
    (0..if example == "auv" { 3 } else { 2 })
        .all(|b| structure_of(g, example, b).is_some_and(|st| verify_structure(&st, &structure_json(&st)).is_ok()))
}

fn verify_inner(g: &GainSet, c: &Claim) -> Result<(Verdict, String), String> {
    let parts: Vec<&str> = c.id.split('/').collect();
    let example = parts.first().copied().unwrap_or("");
    let behavior = parts
        .get(1)
        .and_then(|b| b.strip_prefix('B'))
        .and_then(|b| b.parse::<usize>().ok())
        .map(|b| b - 1);
    match (c.kind.as_str(), behavior) {
        ("structure", Some(b)) => {
            let st = structure_of(g, example, b).ok_or("no such behavior in the gains")?;
            Ok((Verdict::Proved, verify_structure(&st, &c.data)?))
        }
        ("integral-rate", _) | ("error-rate", _) if example == "second_order" || c.kind == "integral-rate" => {
            let a = rate_matrix(g, &c.id).ok_or("no matrix for this claim in the gains")?;
            let given = parse_matrix(&c.data["a"]).ok_or("the claim has no readable matrix a")?;
            if given != a {
                return Err("the matrix a in the certificate is not the one the gains give".into());
            }
            let p = parse_matrix(&c.data["p"]).ok_or("the claim has no readable P")?;
            let alpha = parse_q(&c.data["alpha"]).ok_or("the claim has no readable alpha")?;
            if !alpha.is_positive() {
                return Err("alpha is not positive".into());
            }
            Ok(match rates::verify(&a, &p, &alpha) {
                Ok(d) => (
                    Verdict::Proved,
                    format!("alpha = {} ({:.6}); {d}", exact::to_string(&alpha), exact::to_f64(&alpha)),
                ),
                Err(e) => (
                    Verdict::Refuted,
                    format!("V = q^T P q does not decay at rate alpha = {}: {e}", exact::to_string(&alpha)),
                ),
            })
        }
        ("error-rate", Some(b)) => {
            let st = structure_of(g, example, b).ok_or("no such behavior")?;
            let env = auv_envelope(&st);
            let given: Option<Vec<(Q, Q)>> = c.data["envelope"].as_array().map(|a| {
                a.iter()
                    .filter_map(|x| Some((parse_q(&x["centre"])?, parse_q(&x["radius"])?)))
                    .collect()
            });
            if given.as_ref() != Some(&env.boxes) {
                return Err("the envelope in the certificate is not the stated one".into());
            }
            let (Some(alpha), Some(eps), Some(tau)) = (parse_q(&c.data["alpha"]), parse_q(&c.data["eps"]), parse_q(&c.data["tau"])) else {
                return Err("alpha, eps or tau unreadable".into());
            };
            if !alpha.is_positive() {
                return Err("alpha is not positive".into());
            }
            Ok(match rates::verify_robust(&st, &env, &eps, &tau, &alpha) {
                Ok(d) => (
                    Verdict::Proved,
                    format!("alpha = {} ({:.6}); {d}", exact::to_string(&alpha), exact::to_f64(&alpha)),
                ),
                Err(e) => (
                    Verdict::Refuted,
                    format!(
                        "V~ with eps = {} does not decay at rate {} on the box: {e}",
                        exact::to_string(&eps),
                        exact::to_string(&alpha)
                    ),
                ),
            })
        }
        ("switching", _) => {
            let (v, d, data) = switching_verdict(g, example, structures_proved(g, example));
            if data != c.data {
                return Err("the weights in the certificate are not the ones the gains give".into());
            }
            Ok((v, d))
        }
        ("zeno", _) => {
            let tau = parse_q(&c.data["min_dwell"]).ok_or("no readable min_dwell")?;
            let dwell = match example {
                "second_order" => g.second_order.as_ref().and_then(|x| x.dwell),
                _ => g.auv.as_ref().and_then(|x| x.dwell),
            };
            if dwell.map(|d| exact::from_f64(d.min_dwell)) != Some(tau.clone()) {
                return Err("the dwell in the certificate is not the gains file's".into());
            }
            let (sw, _, _) = switching_verdict(g, example, structures_proved(g, example));
            Ok(zeno_verdict(&tau, &sw))
        }
        _ => Err(format!("unknown claim kind {}", c.kind)),
    }
}
