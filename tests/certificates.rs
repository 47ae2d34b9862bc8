//! Certificates for the paper's gains: every claim proved and re-checked exactly, each
//! integral loop's certified rate within 0.1 % of its spectral abscissa; the committed
//! certificate in proofs/ re-checks and regenerating it gives the same file; and a tamper
//! suite: hundreds of programmatically altered certificates, none false or unbound accepted,
//! every valid one accepted, none panics.

use cfbs::certify::{certify, check, read, Certificate, Verdict};
use cfbs::kernel::statement::derive;
use cfbs::kernel::verify::Evidence;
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
    assert_eq!(report.proved(), 31);
}

#[test]
fn the_committed_certificate_rechecks_and_regenerates_the_same() {
    let file: Certificate = read(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap();
    let report = check(&file, Some(&paper()));
    assert!(report.passed(), "{:?}", report.problems);
    let mut fresh = serde_json::to_value(certify(&paper())).unwrap();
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

/// Whether the kernel accepts `v` as a certificate that proves everything (bound to the
/// paper's gains when `bound`).
fn accepted(v: &Value, bound: bool) -> bool {
    let bytes = serde_json::to_vec(v).unwrap();
    match read(&bytes) {
        Err(_) => false,
        Ok(c) => check(&c, bound.then(paper).as_ref()).passed(),
    }
}

fn claims(v: &mut Value) -> &mut Vec<Value> {
    v["claims"].as_array_mut().unwrap()
}

/// A certificate the kernel writes itself from evidence scaled by `f` (rates scaled down by
/// `f < 1` stay true; the kernel regenerates every text).
fn rescaled(f: &str) -> Value {
    let g = paper();
    let f = cfbs::kernel::rational::parse(f).unwrap();
    let cert = certify(&g);
    let statements = derive(&g);
    let evidence = statements
        .iter()
        .zip(&cert.claims)
        .map(|(s, r)| {
            let e = match Evidence::from_json(&s.subject, &r.evidence).unwrap() {
                Evidence::Rate { alpha, p } => Evidence::Rate { alpha: alpha * &f, p },
                Evidence::EnvelopeRate { alpha, eps, tau } => Evidence::EnvelopeRate {
                    alpha: alpha * &f,
                    eps,
                    tau,
                },
                Evidence::None => Evidence::None,
            };
            (e, Value::Null)
        })
        .collect();
    serde_json::to_value(Certificate::assemble(&g, evidence, "test")).unwrap()
}

#[test]
fn tampered_certificates_never_check() {
    let base = committed();
    assert!(accepted(&base, true) && accepted(&base, false));
    let n = base["claims"].as_array().unwrap().len();
    let kinds = ["structure", "integral-rate", "error-rate", "switching", "zeno", "Structure", ""];
    let mut false_ones: Vec<(String, Value)> = Vec::new();
    let mut push = |name: String, f: &dyn Fn(&mut Value)| {
        let mut v = base.clone();
        f(&mut v);
        false_ones.push((name, v));
    };
    for i in 0..n {
        let kind = base["claims"][i]["kind"].as_str().unwrap().to_string();
        let id = base["claims"][i]["id"].as_str().unwrap().to_string();
        for k in kinds.iter().filter(|k| **k != kind) {
            push(format!("{id}: kind -> {k}"), &|v| {
                claims(v)[i]["kind"] = Value::String(k.to_string())
            });
        }
        for foreign in [
            id.replace("B1", "B4"),
            id.replace("B2", "B0"),
            id.replace("second_order/B1", "second_order/B3"),
            format!("{id}/extra"),
            id.to_uppercase(),
        ] {
            if foreign != id {
                push(format!("{id} -> {foreign}"), &|v| {
                    claims(v)[i]["id"] = Value::String(foreign.clone())
                });
            }
        }
        push(format!("{id} missing"), &|v| {
            claims(v).remove(i);
        });
        push(format!("{id} duplicated"), &|v| {
            let c = claims(v)[i].clone();
            claims(v).push(c);
        });
        push(format!("{id}: extra evidence key"), &|v| {
            claims(v)[i]["evidence"]["beta"] = Value::String("1".into())
        });
        push(format!("{id}: extra record key"), &|v| {
            claims(v)[i]["margin"] = Value::String("1".into())
        });
        push(format!("{id}: statement altered"), &|v| {
            let s = claims(v)[i]["statement"]
                .as_str()
                .unwrap()
                .replace("rate", "speed")
                .replace("V", "W")
                + ".";
            claims(v)[i]["statement"] = Value::String(s);
        });
        push(format!("{id}: detail altered"), &|v| {
            let s = claims(v)[i]["detail"].as_str().unwrap().to_string() + " (checked twice)";
            claims(v)[i]["detail"] = Value::String(s);
        });
        push(format!("{id}: verdict undecided"), &|v| {
            claims(v)[i]["verdict"] = Value::String("undecided".into())
        });
        push(format!("{id}: derived altered"), &|v| {
            let d = &mut claims(v)[i]["derived"];
            if let Some(o) = d.as_object_mut() {
                o.insert("note".into(), Value::String("x".into()));
            }
        });
        if base["claims"][i]["evidence"].get("alpha").is_some() {
            for scale in ["1.01", "2", "100", "-1", "0"] {
                push(format!("{id}: alpha x {scale}"), &|v| {
                    let a = cfbs::kernel::rational::parse(claims(v)[i]["evidence"]["alpha"].as_str().unwrap()).unwrap();
                    let s = a * cfbs::kernel::rational::parse(scale).unwrap();
                    claims(v)[i]["evidence"]["alpha"] = Value::String(cfbs::kernel::rational::to_string(&s));
                });
            }
            push(format!("{id}: evidence dropped, still proved"), &|v| {
                claims(v)[i]["evidence"] = serde_json::json!({})
            });
        }
        if base["claims"][i]["evidence"].get("p").is_some() {
            push(format!("{id}: P entry altered"), &|v| {
                let p = &mut claims(v)[i]["evidence"]["p"];
                p[0][1] = Value::String("100".into());
                p[1][0] = Value::String("100".into());
            });
            push(format!("{id}: P asymmetric"), &|v| {
                claims(v)[i]["evidence"]["p"][0][1] = Value::String("1/3".into())
            });
            push(format!("{id}: P the wrong size"), &|v| {
                claims(v)[i]["evidence"]["p"].as_array_mut().unwrap().pop();
            });
        }
        if let Some(a) = base["claims"][i]["derived"].get("a") {
            let mut a = a.clone();
            a[1][0] = Value::String("-8".into());
            push(format!("{id}: matrix a altered"), &|v| claims(v)[i]["derived"]["a"] = a.clone());
        }
    }
    // a rate claim relabelled as zeno, carrying only a dwell (the v0.1 false "proved")
    let zeno = base["claims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "auv/zeno")
        .unwrap()
        .clone();
    for i in 0..n {
        let id = base["claims"][i]["id"].as_str().unwrap().to_string();
        if id.ends_with("zeno") {
            continue;
        }
        push(format!("{id}: relabelled as zeno"), &|v| {
            let c = &mut claims(v)[i];
            c["kind"] = zeno["kind"].clone();
            c["statement"] = zeno["statement"].clone();
            c["derived"] = zeno["derived"].clone();
            c["detail"] = zeno["detail"].clone();
            c["evidence"] = serde_json::json!({});
        });
    }
    // gains: aliased spellings, altered values, with and without a matching hash
    let rehash = |v: &mut Value| v["gains_sha256"] = Value::String(cfbs::kernel::gains::sha256_hex(&v["gains"]));
    for (path, alias) in [("k_ne", "0.20"), ("k_ne", "2e-1"), ("k_d", "1.0"), ("k_ne", "1/5")] {
        push(format!("gains.auv.{path} = {alias}"), &|v| {
            v["gains"]["auv"][path] = Value::String(alias.into())
        });
        push(format!("gains.auv.{path} = {alias}, rehashed"), &|v| {
            v["gains"]["auv"][path] = Value::String(alias.into());
            rehash(v);
        });
    }
    push("gains.auv.ki[3] = 2".into(), &|v| {
        v["gains"]["auv"]["ki"][3] = Value::String("2".into())
    });
    push("gains.auv.ki[3] = 2, rehashed".into(), &|v| {
        v["gains"]["auv"]["ki"][3] = Value::String("2".into());
        rehash(v);
    });
    push("gains: unknown table, rehashed".into(), &|v| {
        v["gains"]["extra"] = serde_json::json!({"x": "1"});
        rehash(v);
    });
    push("gains.auv.planner.min_dwell = 1, rehashed".into(), &|v| {
        v["gains"]["auv"]["planner"]["min_dwell"] = Value::String("1".into());
        rehash(v);
    });
    push("gains.auv.planner.hysteresis = 0.5, rehashed".into(), &|v| {
        v["gains"]["auv"]["planner"]["hysteresis"] = Value::String("0.5".into());
        rehash(v);
    });
    push("hash altered".into(), &|v| v["gains_sha256"] = Value::String("0".repeat(64)));
    push("version 1".into(), &|v| v["version"] = 1.into());
    push("format".into(), &|v| v["format"] = "cfbs-certificat".into());
    push("unknown top-level key".into(), &|v| v["comment"] = "hi".into());
    push("no claims".into(), &|v| claims(v).clear());
    assert!(false_ones.len() >= 500, "{} tampered certificates", false_ones.len());
    let through: Vec<&String> = false_ones.iter().filter(|(_, v)| accepted(v, false)).map(|(n, _)| n).collect();
    assert!(through.is_empty(), "accepted without --gains: {through:?}");
    // --gains only adds the binding to the paper's gains; it matters where the gains changed
    let bound: Vec<&String> = false_ones
        .iter()
        .filter(|(n, v)| n.starts_with("gains") && accepted(v, true))
        .map(|(n, _)| n)
        .collect();
    assert!(bound.is_empty(), "accepted with --gains: {bound:?}");

    // valid certificates are accepted: reordered, reformatted, rates scaled down with the
    // kernel's own texts, informative fields changed
    let mut reordered = base.clone();
    claims(&mut reordered).reverse();
    let mut notes = base.clone();
    for c in claims(&mut notes) {
        c["solver"] = serde_json::json!({"note": "anything"});
    }
    notes["cfbs_version"] = "9.9.9".into();
    for (name, v) in [
        ("reordered", reordered),
        ("notes", notes),
        ("x1/2", rescaled("1/2")),
        ("x999/1000", rescaled("999/1000")),
    ] {
        assert!(accepted(&v, true), "{name} refused");
    }
    // a liar's rates scaled up, with every text regenerated as if proved, are refuted
    let mut lie = rescaled("101/100");
    for c in claims(&mut lie) {
        c["verdict"] = "proved".into();
    }
    assert!(!accepted(&lie, false));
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
