//! Hostile and careless input, generated: random bytes and structured mutations of every
//! file kind (scenarios of each example, the vehicle, gains, certificates, SOS problems).
//! Each is read as cfbs reads it: no panic, and every refusal names a field.

use cfbs::scenario::{parse_with, Files};
use proptest::prelude::*;
use std::path::Path;

#[path = "common/mutate.rs"]
mod mutate;
use mutate::mutate;

fn scenario(text: &str) -> Result<(), String> {
    match parse_with(text, "fuzz.toml", Files::Folder(Path::new("scenarios"))) {
        Ok(_) => Ok(()),
        Err(e) if !e.field.is_empty() && !e.reason.is_empty() => Err(e.field),
        Err(e) => panic!("an error that names no field: {e:?}"),
    }
}

fn files() -> Vec<String> {
    [
        "scenarios/second_order_paper.toml",
        "scenarios/yaw_wn_sweep.toml",
        "scenarios/auv_triangle.toml",
        "scenarios/auv_surface.toml",
        "scenarios/auv_short_holds.toml",
    ]
    .iter()
    .map(|f| std::fs::read_to_string(f).unwrap())
    .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_are_refused_by_name(file in 0usize..5, line in 0usize..200, value in 0usize..64) {
        let text = mutate(&files()[file], line, value);
        let _ = scenario(&text);
    }

    #[test]
    fn mutated_vehicles_are_refused_by_name(line in 0usize..40, value in 0usize..64) {
        let vehicle = mutate(&std::fs::read_to_string("scenarios/vehicles/cetus2.toml").unwrap(), line, value);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("v.toml"), vehicle).unwrap();
        std::fs::write(dir.path().join("g.toml"), std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap();
        let scn = std::fs::read_to_string("scenarios/auv_triangle.toml").unwrap()
            .replace("vehicles/cetus2.toml", "v.toml").replace("gains/paper.toml", "g.toml");
        if let Err(e) = parse_with(&scn, "fuzz.toml", Files::Folder(dir.path())) {
            prop_assert!(e.field.starts_with("vehicle"), "{e}");
        }
    }

    #[test]
    fn mutated_gains_are_refused_by_name(line in 0usize..80, value in 0usize..64) {
        let text = mutate(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap(), line, value);
        if let Err(e) = cfbs::gains::parse(&text) {
            prop_assert!(!e.field.is_empty() && !e.reason.is_empty(), "{e:?}");
        }
    }

    #[test]
    fn mutated_sos_problems_are_refused_by_name(file in 0usize..4, line in 0usize..12, value in 0usize..64) {
        let name = ["stable_quadratic", "stable_cubic", "unstable", "second_order_b2"][file];
        let text = mutate(&std::fs::read_to_string(format!("scenarios/sos/{name}.toml")).unwrap(), line, value);
        if let Err(e) = cfbs::sos::parse(&text) {
            prop_assert!(!e.field.is_empty() && !e.reason.is_empty(), "{e:?}");
        }
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = scenario(&text);
        let _ = cfbs::gains::parse(&text);
        let _ = cfbs::sos::parse(&text);
        if let Ok(c) = cfbs::certify::read(&bytes) {
            let _ = cfbs::certify::check(&c, None);
        }
    }

    #[test]
    fn mutated_certificates_never_panic(claim in 0usize..31, key in 0usize..6, value in 0usize..10) {
        let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap();
        let values = [
            serde_json::json!(null), serde_json::json!(1), serde_json::json!("1/0"), serde_json::json!("-1"),
            serde_json::json!([]), serde_json::json!({}), serde_json::json!([["1"]]), serde_json::json!("1e99999"),
            serde_json::json!({"alpha": "1"}), serde_json::json!("auv/B1/zeno"),
        ];
        let keys = ["id", "kind", "evidence", "derived", "verdict", "detail"];
        prop_assume!(v["claims"][claim][keys[key]] != values[value]);
        v["claims"][claim][keys[key]] = values[value].clone();
        if let Ok(c) = cfbs::certify::read(&serde_json::to_vec(&v).unwrap()) {
            let r = cfbs::certify::check(&c, None);
            prop_assert!(!r.passed(), "a mutated certificate passed: {} = {}", keys[key], values[value]);
        }
    }
}

#[test]
fn physical_meaning_is_checked() {
    let triangle = std::fs::read_to_string("scenarios/auv_surface.toml").unwrap();
    for (from, to, field) in [
        ("half_width = 30.48", "half_width = -30.48", "surfaces.pool.half_width"),
        ("half_width = 30.48", "half_width = 0", "surfaces.pool.half_width"),
        ("centre = [0.0, 0.0]", "centre = [nan, 0.0]", "surfaces.pool.centre[0]"),
        ("centre_depth = 11.58", "centre_depth = nan", "surfaces.pool.centre_depth"),
        ("rim_depth = 4.88", "rim_depth = 20.0", "surfaces.pool.rim_depth"),
    ] {
        assert!(triangle.contains(from), "{from}");
        let e = scenario(&triangle.replace(from, to)).unwrap_err();
        assert_eq!(e, field, "{to}");
    }
    let vehicle = std::fs::read_to_string("scenarios/vehicles/cetus2.toml").unwrap();
    for (from, to, field) in [
        ("weight = 1156.0", "weight = -1156.0", "vehicle.weight"),
        ("buoyancy = 1152.4437", "buoyancy = 0", "vehicle.buoyancy"),
        ("xuu = 105.16", "xuu = -105.16", "vehicle.xuu"),
        ("nrr = 0.0020", "nrr = -0.002", "vehicle.nrr"),
        ("m = 117.02", "m = \"heavy\"", "vehicle.m"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("v.toml"), vehicle.replace(from, to)).unwrap();
        std::fs::write(
            dir.path().join("g.toml"),
            std::fs::read_to_string("scenarios/gains/paper.toml").unwrap(),
        )
        .unwrap();
        let scn = std::fs::read_to_string("scenarios/auv_triangle.toml")
            .unwrap()
            .replace("vehicles/cetus2.toml", "v.toml")
            .replace("gains/paper.toml", "g.toml");
        let e = parse_with(&scn, "t.toml", Files::Folder(dir.path())).unwrap_err();
        assert_eq!(e.field, field, "{to}: {e}");
    }
    // a plant polynomial that would make every step expensive is refused before the run
    let paper = std::fs::read_to_string("scenarios/second_order_paper.toml").unwrap();
    for f2 in [
        "((x1+x2+1)^64)^8",
        "(x1+x2+1)^30",
        &format!("{}x1{}", "(".repeat(100_000), ")".repeat(100_000)),
    ] {
        let e = scenario(&paper.replace("f2 = \"1\"", &format!("f2 = \"{f2}\""))).unwrap_err();
        assert_eq!(e, "plant.f2", "{f2:.40}");
    }
    // a deep dotted key does not make a huge message; a CR-only file is named by line
    let dotted = format!("example = \"second-order\"\n{} = 1\n", vec!["a"; 100_000].join("."));
    let e = parse_with(&dotted, "d.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
    assert!(e.to_string().len() < 1000, "{} bytes", e.to_string().len());
}

/// Finite numbers far beyond anything a vehicle meets are refused by name, before any
/// run: they overflowed `V` and the field to infinity (a current's 1e300 m/s random part
/// gave `V' = -inf`), or turned every check vacuous. The bound itself is accepted.
#[test]
fn huge_physical_numbers_are_refused_by_name() {
    let triangle = std::fs::read_to_string("scenarios/auv_triangle.toml").unwrap();
    let ints = "integral_errors = [0.02, 0.02, 0.005, 0.005, 0.005]";
    let env = |table: &str| triangle.replace("[initial]", &format!("{table}\n[initial]"));
    let start = |line: &str| triangle.replace(ints, &format!("{ints}\n{line}"));
    let refused = [
        (start("position = [1e300, 0.0, 1.0]"), "initial.position[0]"),
        (start("velocity = [0.0, 0.0, 25.0]"), "initial.velocity[2]"),
        (start("rates = [0.0, 1e10, 0.0]"), "initial.rates[1]"),
        (start("attitude = [0.0, 0.0, 1e10]"), "initial.attitude[2]"),
        (
            triangle.replace(ints, "integral_errors = [1e300, 0.02, 0.005, 0.005, 0.005]"),
            "initial.integral_errors[0]",
        ),
        (
            env("[environment.current]\nconstant = [1e300, 0.0, 0.0]"),
            "environment.current.constant[0]",
        ),
        (env("[environment.current]\nsigma = 1e300\ntau = 30.0"), "environment.current.sigma"),
        (env("[environment.current]\nsigma = 0.01\ntau = 1e-300"), "environment.current.tau"),
        (env("[environment.noise]\nposition = 1e300"), "environment.noise.position"),
        (env("[environment]\nmodel_error = 1e300"), "environment.model_error"),
        (triangle.replacen("depth = 1.5", "depth = 1e300", 1), "segment[0].depth"),
        (triangle.replacen("speed = 0.5", "speed = 1e300", 1), "segment[1].speed"),
        (
            triangle.replacen("to = [20.0, 0.0, 1.5]", "to = [1e300, 0.0, 1.5]", 1),
            "segment[1].to[0]",
        ),
        (triangle.replacen("duration = 30.0", "duration = 1e300", 1), "segment[0].duration"),
        (triangle.replace("min_dwell = 5.0", "min_dwell = 1e300"), "planner.min_dwell"),
        (
            triangle.replace("arrival_radius = 1.0", "arrival_radius = 1e300"),
            "planner.arrival_radius",
        ),
        (triangle.replace("t_end = 400.0\ndt = 0.01", "t_end = 1e300\ndt = 1e299"), "t_end"),
        (
            triangle.replacen(
                "attitude = [0.0, 0.0, 0.0]",
                "attitude = [0.0, 0.0, { kind = \"sine\", amplitude = 10.0, omega = 1e300 }]",
                1,
            ),
            "segment[0].attitude[2].omega",
        ),
    ];
    for (text, field) in refused {
        assert_ne!(text, triangle, "{field}: the mutation must apply");
        let e = parse_with(&text, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
    for text in [
        start("velocity = [0.0, 0.0, 20.0]"),
        env("[environment.current]\nsigma = 10.0\ntau = 0.01"),
        env("[environment]\nmodel_error = 10.0"),
    ] {
        parse_with(&text, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    }
    let rov = std::fs::read_to_string("scenarios/bluerov2_survey.toml").unwrap();
    for (from, to, field) in [
        ("t_end", "model_error = 1e300\nt_end", "model_error"),
        ("t_end", "current = [0.0, 1e300, 0.0]\nt_end", "current[1]"),
    ] {
        let e = parse_with(&rov.replacen(from, to, 1), "r.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
}
