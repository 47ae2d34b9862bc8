//! The kernel's tamper suite: hundreds of programmatically altered copies of the committed
//! certificate (`proofs/certificates/paper.json`): relabelled kinds, foreign, extra, missing
//! and duplicated ids, altered or extra keys, rates scaled up, aliased or altered gains with
//! and without a recomputed hash, altered texts and verdicts, dissipation gains scaled
//! down or dropped, a rate claim dressed as a zeno
//! claim. None that is false or unbound is accepted, every valid variant is, none panics.

use cfbs_derivations::check;
use cfbs_derivations::derive;
use cfbs_kernel::certificate::{read, Certificate};
use cfbs_kernel::verify::Evidence;
use serde_json::Value;

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(path)
}

fn paper() -> cfbs_derivations::GainSet {
    cfbs_derivations::from_toml(&std::fs::read_to_string(root("scenarios/gains/paper.toml")).unwrap()).unwrap()
}

fn committed() -> Value {
    serde_json::from_slice(&std::fs::read(root("proofs/certificates/paper.json")).unwrap()).unwrap()
}

fn committed_certificate() -> Certificate {
    read(&std::fs::read(root("proofs/certificates/paper.json")).unwrap()).unwrap()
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
    let f = cfbs_kernel::rational::parse(f).unwrap();
    let cert = committed_certificate();
    let statements = derive(&g);
    let evidence = statements
        .iter()
        .zip(&cert.claims)
        .map(|(s, r)| {
            let e = match Evidence::from_json(&s.subject, &r.evidence).unwrap() {
                Evidence::Rate { alpha, p } => Evidence::Rate { alpha: alpha * &f, p },
                Evidence::EnvelopeRate { alpha, aug } => Evidence::EnvelopeRate { alpha: alpha * &f, aug },
                Evidence::Dissipation { alpha, gamma, p } => Evidence::Dissipation {
                    alpha: alpha * &f,
                    gamma,
                    p,
                },
                Evidence::EnvelopeDissipation {
                    alpha,
                    aug,
                    gamma,
                    gamma_e,
                } => Evidence::EnvelopeDissipation {
                    alpha: alpha * &f,
                    aug,
                    gamma,
                    gamma_e,
                },
                other => other,
            };
            (e, Value::Null)
        })
        .collect();
    serde_json::to_value(cfbs_derivations::assemble(&g, evidence, "test")).unwrap()
}

#[test]
fn tampered_certificates_never_check() {
    let base = committed();
    assert!(accepted(&base, true) && accepted(&base, false));
    let n = base["claims"].as_array().unwrap().len();
    let kinds = [
        "structure",
        "integral-rate",
        "error-rate",
        "dissipation",
        "switching",
        "zeno",
        "Structure",
        "",
    ];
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
        // (a claim through the code is only made by a tool that runs the code: the kernel
        // checks those a certificate holds, and cfbs check asks for them, tests/proof.rs)
        if !id.contains("/code-") {
            push(format!("{id} missing"), &|v| {
                claims(v).remove(i);
            });
        }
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
                    let a = cfbs_kernel::rational::parse(claims(v)[i]["evidence"]["alpha"].as_str().unwrap()).unwrap();
                    let s = a * cfbs_kernel::rational::parse(scale).unwrap();
                    claims(v)[i]["evidence"]["alpha"] = Value::String(cfbs_kernel::rational::to_string(&s));
                });
            }
            push(format!("{id}: evidence dropped, still proved"), &|v| {
                claims(v)[i]["evidence"] = serde_json::json!({})
            });
        }
        if base["claims"][i]["evidence"].get("gamma").is_some() {
            for scale in ["99/100", "1/2", "-1", "0"] {
                push(format!("{id}: gamma x {scale}"), &|v| {
                    let g = cfbs_kernel::rational::parse(claims(v)[i]["evidence"]["gamma"].as_str().unwrap()).unwrap();
                    let s = g * cfbs_kernel::rational::parse(scale).unwrap();
                    claims(v)[i]["evidence"]["gamma"] = Value::String(cfbs_kernel::rational::to_string(&s));
                });
            }
            push(format!("{id}: gamma dropped"), &|v| {
                claims(v)[i]["evidence"].as_object_mut().unwrap().remove("gamma");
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
    let rehash = |v: &mut Value| v["gains_sha256"] = Value::String(cfbs_kernel::gains::sha256_hex(&v["gains"]));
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
