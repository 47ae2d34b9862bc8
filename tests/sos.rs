//! `cfbs sos`: proves known globally stable polynomial systems (exact rational Gram
//! certificates), including the second-order example with polynomial f1; does not prove an
//! unstable one; rejects a malformed problem with exit 2.

use std::process::Command;

fn sos(path: &str) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs")).args(["sos", path]).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)),
    )
}

#[test]
fn stable_systems_are_proved_and_the_unstable_one_is_not() {
    for f in ["stable_quadratic", "stable_cubic", "second_order_b2"] {
        let (code, text) = sos(&format!("scenarios/sos/{f}.toml"));
        assert_eq!(code, 0, "{f}: {text}");
        assert!(text.contains("PROVED") && text.contains("V = "), "{text}");
    }
    let (code, text) = sos("scenarios/sos/stable_quadratic.toml");
    assert!(text.contains("globally asymptotically stable"), "strict: {text}");
    let (code2, text2) = sos("scenarios/sos/stable_cubic.toml");
    assert!(
        code == 0 && code2 == 0 && text2.contains("NOT shown asymptotically stable"),
        "non-strict: {text2}"
    );
    let (code, text) = sos("scenarios/sos/unstable.toml");
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("NOT PROVED"));
}

#[test]
fn the_proved_v_really_is_a_lyapunov_function() {
    // independent of the Gram certificate: evaluate V and V' of the printed V on a grid
    let text = std::fs::read_to_string("scenarios/sos/stable_quadratic.toml").unwrap();
    let (p, f) = cfbs::sos::parse(&text).unwrap();
    let r = cfbs::sos::solve(&p, &f);
    assert!(r.proved, "{}", r.detail);
    let v = r.v.unwrap();
    let h = 1e-6;
    for i in -10..=10 {
        for j in -10..=10 {
            let x = [i as f64 * 0.3, j as f64 * 0.3];
            if i == 0 && j == 0 {
                continue;
            }
            let grad = [
                (v.eval(&[x[0] + h, x[1]]) - v.eval(&[x[0] - h, x[1]])) / (2.0 * h),
                (v.eval(&[x[0], x[1] + h]) - v.eval(&[x[0], x[1] - h])) / (2.0 * h),
            ];
            let vdot = grad[0] * f[0].eval(&x) + grad[1] * f[1].eval(&x);
            assert!(v.eval(&x) > 0.0 && vdot < 0.0, "at {x:?}: V = {}, V' = {vdot}", v.eval(&x));
        }
    }
}

#[test]
fn a_center_is_stable_but_not_asymptotically() {
    let dir = tempfile::tempdir().unwrap();
    let center = "variables = [\"x1\", \"x2\"]\nfield = [\"x2\", \"-x1\"]\ndegree = 2\n";
    let p = dir.path().join("center.toml");
    std::fs::write(&p, center).unwrap();
    let (code, text) = sos(p.to_str().unwrap());
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("NOT shown asymptotically stable") && !text.contains("globally asymptotically stable"),
        "{text}"
    );
    std::fs::write(&p, format!("{center}strict = true\n")).unwrap();
    let (code, text) = sos(p.to_str().unwrap());
    assert_eq!(code, 1, "a center has no strict Lyapunov function: {text}");
}

#[test]
fn malformed_problems_exit_2() {
    let dir = std::env::temp_dir();
    for (name, body) in [
        ("odd", "variables = [\"x\"]\nfield = [\"-x\"]\ndegree = 3\n"),
        ("count", "variables = [\"x\", \"y\"]\nfield = [\"-x\"]\ndegree = 2\n"),
        ("constant", "variables = [\"x\"]\nfield = [\"1 - x\"]\ndegree = 2\n"),
        ("unknown", "variables = [\"x\"]\nfield = [\"-y\"]\ndegree = 2\n"),
    ] {
        let p = dir.join(format!("cfbs-sos-{}-{name}.toml", std::process::id()));
        std::fs::write(&p, body).unwrap();
        let (code, text) = sos(p.to_str().unwrap());
        assert_eq!(code, 2, "{name}: {text}");
        assert!(!text.contains("panicked"));
    }
}

#[test]
fn hostile_problems_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let deep = format!("{}x1{}", "(".repeat(100_000), ")".repeat(100_000));
    let minus = format!("{}x1", "-".repeat(100_000));
    for (name, field0, vars, why) in [
        ("parens", deep.as_str(), "\"x1\", \"x2\"", "characters"),
        ("minus", minus.as_str(), "\"x1\", \"x2\"", "characters"),
        (
            "nested",
            &format!("{}x1{}", "(".repeat(100), ")".repeat(100)),
            "\"x1\", \"x2\"",
            "nested",
        ),
        ("power", "((x1+x2+1)^64)^8", "\"x1\", \"x2\"", "degree"),
        ("gram", "-x1^21", "\"x1\", \"x2\"", "too large"),
        ("twice", "-x1", "\"x1\", \"x1\"", "twice"),
        ("empty", "-x1", "\"\", \"x1\"", "not a name"),
    ] {
        let p = dir.path().join(format!("{name}.toml"));
        std::fs::write(&p, format!("variables = [{vars}]\nfield = [\"{field0}\", \"-x1\"]\ndegree = 2\n")).unwrap();
        let (code, text) = sos(p.to_str().unwrap());
        assert_eq!(code, 2, "{name}: {}", &text[..text.len().min(300)]);
        assert!(text.contains(why), "{name}: {}", &text[..text.len().min(300)]);
    }
}
