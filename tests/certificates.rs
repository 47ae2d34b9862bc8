//! Certificates for the paper's gains: every claim proved and re-checked exactly; each
//! integral loop's certified rate within 1 % of its spectral abscissa; tampering with a
//! rate, a matrix entry or a gain makes `cfbs check` exit 1 naming the claim; the committed
//! certificate in proofs/ re-checks and regenerating it gives the same verdicts.

use cfbs::certify::{certify, check, Certificate, Verdict};
use serde_json::Value;
use std::process::Command;

fn paper() -> cfbs::gains::GainSet {
    cfbs::gains::parse(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap()
}

fn cfbs(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)),
    )
}

/// The slowest decay of `s^2 + K s + Ki`: `-max Re(root)`.
fn abscissa(k: f64, ki: f64) -> f64 {
    let disc = k * k - 4.0 * ki;
    if disc >= 0.0 {
        (k - disc.sqrt()) / 2.0
    } else {
        k / 2.0
    }
}

#[test]
fn paper_gains_are_certified_and_rates_are_tight() {
    let cert = certify(&paper());
    cert.assert_proved();
    let a = paper().auv.unwrap();
    let g = &a.behaviors[1];
    let loops = [
        ("u", g.k_vel[0], g.ki[0]),
        ("w", g.k_vel[1], g.ki[1]),
        ("p", g.k_rate[0], g.ki[2]),
        ("q", g.k_rate[1], g.ki[3]),
        ("r", g.k_rate[2], g.ki[4]),
    ];
    for (name, k, ki) in loops {
        let c = cert.claim(&format!("auv/B2/integral-rate/{name}")).unwrap();
        let alpha = cfbs::exact::to_f64(&cfbs::exact::parse(c.data["alpha"].as_str().unwrap()).unwrap());
        let best = abscissa(k, ki);
        assert!(alpha <= best && alpha >= 0.99 * best, "{name}: {alpha} vs {best}");
    }
    let q = cert.claim("auv/B2/integral-rate/q").unwrap();
    let alpha: f64 = cfbs::exact::to_f64(&cfbs::exact::parse(q.data["alpha"].as_str().unwrap()).unwrap());
    assert!((alpha - 0.2087).abs() < 0.002, "s^2 + 5 s + 1: {alpha}");
    assert!(check(&cert, Some(&paper())).problems.is_empty());
}

fn tampered(f: impl Fn(&mut Value)) -> (i32, String) {
    let mut v: Value = serde_json::from_slice(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap();
    f(&mut v);
    let path = std::env::temp_dir().join(format!("cfbs-tampered-{}-{}.json", std::process::id(), rand_suffix(&v)));
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    cfbs(&["check", path.to_str().unwrap()])
}

fn rand_suffix(v: &Value) -> usize {
    v.to_string().len()
}

fn claim_mut<'a>(v: &'a mut Value, id: &str) -> &'a mut Value {
    v["claims"].as_array_mut().unwrap().iter_mut().find(|c| c["id"] == id).unwrap()
}

#[test]
fn cli_certify_then_check_and_tampering() {
    let out = std::env::temp_dir().join(format!("cfbs-cert-{}.json", std::process::id()));
    let (code, text) = cfbs(&["certify", "scenarios/gains/paper.toml", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    let (code, text) = cfbs(&["check", out.to_str().unwrap(), "--gains", "scenarios/gains/paper.toml"]);
    assert_eq!(code, 0, "{text}");

    let (code, text) = tampered(|v| claim_mut(v, "auv/B2/integral-rate/q")["data"]["alpha"] = Value::String("1/4".into()));
    assert_eq!(code, 1);
    assert!(text.contains("auv/B2/integral-rate/q") && text.contains("witness"), "{text}");

    let (code, text) = tampered(|v| {
        let p = &mut claim_mut(v, "second_order/B1/integral-rate")["data"]["p"];
        p[0][1] = Value::String("100".into());
        p[1][0] = Value::String("100".into());
    });
    assert_eq!(code, 1);
    assert!(text.contains("second_order/B1/integral-rate"), "{text}");

    let (code, text) = tampered(|v| claim_mut(v, "auv/B1/integral-rate/u")["data"]["a"][1][0] = Value::String("-8".into()));
    assert_eq!(code, 1);
    assert!(text.contains("auv/B1/integral-rate/u"), "{text}");

    let (code, text) = tampered(|v| v["gains"]["auv"]["ki"][3] = Value::String("2.0".into()));
    assert_eq!(code, 1);
    assert!(text.contains("gains altered"), "{text}");
    assert!(text.contains("auv/B1/structure") || text.contains("integral-rate/q"), "{text}");

    let (code, _) = cfbs(&["check", "proofs/no-such-certificate.json"]);
    assert_eq!(code, 2);
    let (code, text) = cfbs(&["certify", "scenarios/auv_triangle.toml", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{text}");
}

#[test]
fn the_committed_certificate_rechecks_and_regenerates_the_same() {
    let committed: Certificate = serde_json::from_slice(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap();
    let report = check(&committed, Some(&paper()));
    assert!(report.problems.is_empty(), "{:?}", report.problems);
    let fresh = certify(&paper());
    assert_eq!(fresh.gains_sha256, committed.gains_sha256);
    let verdicts = |c: &Certificate| c.claims.iter().map(|x| (x.id.clone(), x.verdict.clone())).collect::<Vec<_>>();
    assert_eq!(verdicts(&fresh), verdicts(&committed));
    assert!(fresh.claims.iter().all(|c| c.verdict == Verdict::Proved));
}

#[test]
fn a_mismatched_integral_weight_leaves_the_switching_claim_undecided() {
    let text = std::fs::read_to_string("scenarios/gains/paper.toml")
        .unwrap()
        .replace("[auv.planner]", "[auv.b2]\nki = [12.0, 9.0, 1.0, 1.0, 16.0]\n\n[auv.planner]");
    let cert = certify(&cfbs::gains::parse(&text).unwrap());
    let sw = cert.claim("auv/switching").unwrap();
    assert_eq!(sw.verdict, Verdict::Undecided);
    assert!(sw.detail.contains("e_u"), "{}", sw.detail);
    assert!(cert
        .claims
        .iter()
        .filter(|c| c.id.contains("integral-rate"))
        .all(|c| c.verdict == Verdict::Proved));
}
