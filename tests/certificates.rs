//! Certificates for the paper's gains: every claim proved and re-checked exactly, each
//! integral loop's certified rate within 0.1 % of its spectral abscissa; the committed
//! certificate in proofs/ re-checks and regenerating it gives the same file; twenty-digit
//! gains stay exact; the CLI. (The tamper suite is the kernel's own:
//! `crates/cfbs-kernel/tests/tamper.rs`.)

use cfbs::certify::{certify, check, read, Certificate, Verdict};
use serde_json::Value;
use std::process::Command;

fn paper() -> cfbs::gains::GainSet {
    cfbs::gains::parse(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap()
}

fn committed() -> Value {
    serde_json::from_slice(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap()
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

fn rate(c: &Certificate, id: &str) -> f64 {
    let r = c.claim(id).unwrap();
    cfbs::kernel::rational::to_f64(&cfbs::kernel::rational::parse(r.evidence["alpha"].as_str().unwrap()).unwrap())
}

#[test]
fn paper_gains_are_certified_and_rates_are_tight() {
    let cert = certify(&paper());
    cert.assert_proved();
    for (name, k, ki) in [("u", 4.8, 9.0), ("w", 4.8, 9.0), ("p", 4.8, 1.0), ("q", 5.0, 1.0), ("r", 4.0, 16.0)] {
        let alpha = rate(&cert, &format!("auv/B2/integral-rate/{name}"));
        let best = abscissa(k, ki);
        assert!(alpha < best && alpha >= 0.999 * best, "{name}: {alpha} vs {best}");
    }
    // today's whole-system rates are at least what version 0.1 certified
    for (id, before) in [
        ("auv/B1/error-rate", 0.012351),
        ("auv/B2/error-rate", 0.050199),
        ("auv/B3/error-rate", 0.012351),
    ] {
        assert!(rate(&cert, id) >= before, "{id}: {}", rate(&cert, id));
    }
    let report = check(&cert, Some(&paper()));
    assert!(report.passed(), "{:?}", report.problems);
    assert_eq!(report.proved(), 36);
    // each dissipation claim trades part of its behavior's rate for a finite gain
    for b in ["second_order/B1", "second_order/B2", "auv/B1", "auv/B2", "auv/B3"] {
        let (alpha, full) = (rate(&cert, &format!("{b}/dissipation")), rate(&cert, &format!("{b}/error-rate")));
        assert!(alpha > 0.0 && alpha < full, "{b}: {alpha} vs {full}");
        let gamma = cert.claim(&format!("{b}/dissipation")).unwrap().evidence["gamma"]
            .as_str()
            .unwrap()
            .to_string();
        let gamma = cfbs::kernel::rational::to_f64(&cfbs::kernel::rational::parse(&gamma).unwrap());
        assert!(gamma.is_finite() && gamma > 0.0, "{b}: gamma {gamma}");
    }
}

#[test]
fn the_committed_certificate_rechecks_and_regenerates_the_same() {
    let file: Certificate = read(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap();
    let report = check(&file, Some(&paper()));
    assert!(report.passed(), "{:?}", report.problems);
    // the registry's (cfbs certify's): with the claims proved through the code
    let mut fresh = serde_json::to_value(
        cfbs::Registry::builtin()
            .certify_file(std::path::Path::new("scenarios/gains/paper.toml"))
            .unwrap(),
    )
    .unwrap();
    let mut old = committed();
    // solver notes hold timings; everything else must be identical
    for v in [&mut fresh, &mut old] {
        for c in v["claims"].as_array_mut().unwrap() {
            c["solver"] = Value::Null;
        }
    }
    assert_eq!(
        fresh, old,
        "regenerate with: cfbs certify scenarios/gains/paper.toml -o proofs/certificates/paper.json"
    );
}

#[test]
fn twenty_digit_gains_stay_exact_through_certify_and_check() {
    let text = std::fs::read_to_string("scenarios/gains/paper.toml").unwrap();
    let long = text.replace("k_ne = 0.2", "k_ne = 0.20000000000000000001");
    let g = cfbs::gains::parse(&long).unwrap();
    let cert = certify(&g);
    cert.assert_proved();
    assert_eq!(cert.gains["auv"]["k_ne"], "0.20000000000000000001");
    assert!(check(&cert, Some(&g)).passed());
    let nu_n = &cert.claim("auv/B1/structure").unwrap().derived["k"][0];
    assert_eq!(nu_n, "20000000000000000001/100000000000000000000");
    for digit in ["0.20000000000000000002", "0.20000000000000000011", "0.2"] {
        let other = cfbs::gains::parse(&text.replace("k_ne = 0.2", &format!("k_ne = {digit}"))).unwrap();
        assert_ne!(other.sha256(), g.sha256(), "{digit}");
        assert!(!check(&cert, Some(&other)).passed(), "{digit} passes --gains");
    }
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
    assert_eq!(cert.claim("auv/zeno").unwrap().verdict, Verdict::Undecided);
    let report = check(&cert, None);
    assert!(report.problems.is_empty() && !report.passed(), "undecided is not passed");
}

fn claims(v: &mut Value) -> &mut Vec<Value> {
    v["claims"].as_array_mut().unwrap()
}

#[test]
fn cli_certify_check_and_malformed_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.json");
    let o = out.to_str().unwrap();
    let (code, text) = cfbs(&["certify", "scenarios/gains/paper.toml", "-o", o]);
    assert_eq!(code, 0, "{text}");
    let (code, text) = cfbs(&["check", o, "--gains", "scenarios/gains/paper.toml"]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("auv/B2/integral-rate/q rate 0.2086"), "prints verified rates: {text}");

    let mut v = committed();
    claims(&mut v)[5]["kind"] = "zeno".into();
    std::fs::write(&out, serde_json::to_vec(&v).unwrap()).unwrap();
    let (code, text) = cfbs(&["check", o]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("REJECTED") && text.contains("kind"), "{text}");

    for (bad, field) in [
        ("{", "(file)"),
        ("[]", "(file)"),
        ("{\"format\": 3}", "format"),
        ("\u{0}\u{1}", "(file)"),
    ] {
        std::fs::write(&out, bad).unwrap();
        let (code, text) = cfbs(&["check", o]);
        assert_eq!(code, 2, "{bad}: {text}");
        assert!(text.contains(field), "{bad}: {text}");
    }
    let mut v = committed();
    claims(&mut v)[1]["evidence"]["alpha"] = Value::String(format!("1e-{}", i64::MAX));
    std::fs::write(&out, serde_json::to_vec(&v).unwrap()).unwrap();
    let (code, text) = cfbs(&["check", o]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("evidence.alpha"), "{text}");

    let (code, _) = cfbs(&["check", "proofs/no-such-certificate.json"]);
    assert_eq!(code, 2);
    let (code, text) = cfbs(&["certify", "scenarios/auv_triangle.toml", "-o", o]);
    assert_eq!(code, 2, "{text}");
    let (code, text) = cfbs(&["certify", "scenarios/gains/paper.toml", "-o", dir.path().to_str().unwrap()]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("folder"), "{text}");
}
