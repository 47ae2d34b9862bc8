//! Hostile and careless input, generated: random bytes and structured mutations of every
//! file kind (scenarios of each example, the vehicle, gains, certificates, SOS problems).
//! Each is read as cfbs reads it: no panic, and every refusal names a field.

use cfbs::parse_scenario_with;
use cfbs::scenario::Files;
use proptest::prelude::*;
use std::path::Path;

#[path = "common/mutate.rs"]
mod mutate;
use mutate::mutate;

fn scenario(text: &str) -> Result<(), String> {
    match parse_scenario_with(text, "fuzz.toml", Files::Folder(Path::new("scenarios"))) {
        Ok(_) => Ok(()),
        Err(e) if !e.field.is_empty() && !e.reason.is_empty() => Err(e.field),
        Err(e) => panic!("an error that names no field: {e:?}"),
    }
}

fn read(file: &str) -> String {
    std::fs::read_to_string(file).unwrap()
}

/// Parses `text` as a scenario whose referenced files are in `scenarios/`.
fn parse(text: &str) -> Result<cfbs::Scenario, cfbs::scenario::ScenarioError> {
    parse_scenario_with(text, "v.toml", Files::Folder(Path::new("scenarios")))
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
        if let Err(e) = parse_scenario_with(&scn, "fuzz.toml", Files::Folder(dir.path())) {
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
        let e = parse_scenario_with(&scn, "t.toml", Files::Folder(dir.path())).unwrap_err();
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
    let e = parse_scenario_with(&dotted, "d.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
    assert!(e.to_string().len() < 1000, "{} bytes", e.to_string().len());
}

/// Values no vehicle can be given, or written in the wrong unit, are refused by name before
/// the run: a depth above the water (positive down: a sign slip), and a step that does not
/// resolve the fastest command filter (a time in ms). The boundary itself is accepted.
#[test]
fn impossible_or_mis_united_values_are_refused_by_name() {
    let auv = read("scenarios/auv_triangle.toml");
    let rov = read("scenarios/bluerov2_survey.toml");
    let second = read("scenarios/second_order_paper.toml");
    let field = read("scenarios/auv_triangle_field.toml");
    let sine = "depth = { kind = \"sine\", offset = 1.0, amplitude = 1.5, omega = 0.1 }";
    for (text, from, to, field, why) in [
        (&auv, "depth = 1.5", "depth = -1.5", "segment[0].depth", "above the water surface"),
        (&auv, "depth = 1.5", sine, "segment[0].depth", "-0.5 m is above the water surface"),
        (
            &auv,
            "to = [20.0, 0.0, 1.5]",
            "to = [20.0, 0.0, -3.0]",
            "segment[1].to[2]",
            "above the water",
        ),
        (
            &auv,
            "[initial]",
            "[initial]\nposition = [0.0, 0.0, -1.0]",
            "initial.position[2]",
            "above the water",
        ),
        (
            &auv,
            "dt = 0.01",
            "dt = 10.0",
            "dt",
            "does not resolve the fastest command filter (wn = 12 rad/s)",
        ),
        (&auv, "dt = 0.01", "dt = 0.1", "dt", "give dt <= 0.0833 s"),
        (
            &rov,
            "pose_deg = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]\nintegral",
            "pose_deg = [0.0, 0.0, -2.0, 0.0, 0.0, 0.0]\nintegral",
            "initial.pose_deg[2]",
            "above the water",
        ),
        (
            &rov,
            "duration = 10.0\npose_deg = [0.0, 0.0, 2.0",
            "duration = 10.0\npose_deg = [0.0, 0.0, -0.1",
            "segment[0].pose_deg[2]",
            "above the water",
        ),
        (
            &rov,
            "to = [20.0, 0.0, 2.0]",
            "to = [20.0, 0.0, -2.0]",
            "segment[1].to[2]",
            "above the water",
        ),
        (&rov, "dt = 0.01", "dt = 0.2", "dt", "wn = 8 rad/s"),
        (&second, "dt = 1e-3", "dt = 0.05", "dt", "wn = 100 rad/s"),
        (&auv, "thrust_limit = 100.0", "thrust_limit = 0.8", "thrust_limit", "not a fraction"),
        (
            &field,
            "attitude_deg = 0.2",
            "attitude_deg = 50.0",
            "environment.noise.attitude_deg",
            "<= 30 deg",
        ),
        (
            &field,
            "rate_deg = 0.1",
            "rate_deg = 100.0",
            "environment.noise.rate_deg",
            "<= 90 deg/s",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let e = parse(&text.replacen(from, to, 1)).unwrap_err();
        assert_eq!(e.field, field, "{to}: {e}");
        assert!(e.reason.contains(why), "{to}: {e}");
    }
    // the referenced files in another unit: a rate limit in deg/s where rad/s is read, a
    // mass in g, a displaced volume in litres
    let in_files = |text: &str, name: &str, from: &str, to: &str| {
        let original = cfbs::scenario::EMBEDDED_FILES.iter().find(|(n, _)| *n == name).unwrap().1;
        assert!(original.contains(from), "{from}");
        let files = cfbs::scenario::embedded_with(name, &original.replacen(from, to, 1));
        parse_scenario_with(text, "v.toml", Files::Memory(&files)).unwrap_err()
    };
    for (text, name, from, to, field, why) in [
        (
            &auv,
            "gains/paper.toml",
            "limit = 0.17453292519943295",
            "limit = 10.0",
            "gains.auv.filters.rate[0].limit",
            "10 deg/s is 0.174533 rad/s",
        ),
        (
            &auv,
            "vehicles/cetus2.toml",
            "m = 117.02",
            "m = 117020.0",
            "vehicle.weight",
            "a mass in g",
        ),
        (
            &auv,
            "vehicles/cetus2.toml",
            "buoyancy = 1152.4437",
            "buoyancy = 117.5",
            "vehicle.buoyancy",
            "0.102 times the weight",
        ),
        (
            &rov,
            "vehicles/bluerov2_heavy.toml",
            "volume = 0.0134",
            "volume = 13.4",
            "vehicle.volume",
            "litres",
        ),
    ] {
        let e = in_files(text, name, from, to);
        assert_eq!(e.field, field, "{to}: {e}");
        assert!(e.reason.contains(why), "{to}: {e}");
    }
    let e = in_files(&rov, "gains/bluerov2.toml", "limit = 0.6, rate = 0.5", "limit = 30.0, rate = 0.5");
    assert_eq!(e.field, "gains.bluerov2.filters.velocity[5].limit", "{e}");
    // within the bounds: at the surface, and a step under 1 / wn
    for (text, from, to) in [
        (&auv, "depth = 1.5", "depth = 0.0"),
        (
            &auv,
            "depth = 1.5",
            "depth = { kind = \"sine\", offset = 1.0, amplitude = 1.0, omega = 0.1 }",
        ),
        (&auv, "dt = 0.01", "dt = 0.0625"),
        (&rov, "to = [20.0, 0.0, 2.0]", "to = [20.0, 0.0, 0.0]"),
        (&second, "dt = 1e-3", "dt = 0.01"),
    ] {
        assert!(parse(&text.replacen(from, to, 1)).is_ok(), "{to}");
    }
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
        (start("rates = [0.0, 1e10, 0.0]"), "initial.rates_deg[1]"),
        (start("attitude = [0.0, 0.0, 1e10]"), "initial.attitude_deg[2]"),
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
                "attitude_deg = [0.0, 0.0, 0.0]",
                "attitude_deg = [0.0, 0.0, { kind = \"sine\", amplitude = 10.0, omega = 1e300 }]",
                1,
            ),
            "segment[0].attitude_deg[2].omega",
        ),
    ];
    for (text, field) in refused {
        assert_ne!(text, triangle, "{field}: the mutation must apply");
        let e = parse_scenario_with(&text, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
    for text in [
        start("velocity = [0.0, 0.0, 20.0]"),
        env("[environment.current]\nsigma = 10.0\ntau = 0.01"),
        env("[environment]\nmodel_error = 10.0"),
    ] {
        parse_scenario_with(&text, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    }
    let rov = std::fs::read_to_string("scenarios/bluerov2_survey.toml").unwrap();
    for (from, to, field) in [
        ("t_end", "model_error = 1e300\nt_end", "model_error"),
        ("t_end", "current = [0.0, 1e300, 0.0]\nt_end", "current[1]"),
    ] {
        let e = parse_scenario_with(&rov.replacen(from, to, 1), "r.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
}

/// The same for the numbers that have no vehicle behind them: the second-order example's
/// initial state and model error (no unit), the yaw example's initial heading, rate and
/// integral error and command, the second-order commands, and a surface's position, size
/// and depth. A second-order start at 1e150
/// overflowed `V~` and its summary printed a 300-digit ratio; a bowl 1e308 m deep was
/// simulated. The bounds themselves are accepted.
#[test]
fn huge_numbers_of_the_examples_and_the_surfaces_are_refused_by_name() {
    let read = |f: &str| std::fs::read_to_string(format!("scenarios/{f}")).unwrap();
    let (so, yaw, pool) = (read("second_order_paper.toml"), read("yaw_wn_sweep.toml"), read("auv_surface.toml"));
    let bowl = "kind = \"bowl\"\ncentre = [0.0, 0.0]\nhalf_length = 45.72\nhalf_width = 30.48\ncentre_depth = 11.58\nrim_depth = 4.88";
    assert!(pool.contains(bowl));
    let hull = |line: &str| {
        let mut h = [
            "kind = \"wigley-hull\"",
            "centre = [0.0, 0.0]",
            "length = 40.0",
            "beam = 8.0",
            "draft = 4.0",
        ];
        let key = line.split(" = ").next().unwrap();
        h.iter_mut().filter(|l| l.starts_with(key)).for_each(|l| *l = line);
        pool.replace(bowl, &h.join("\n"))
    };
    let cases = [
        (so.replace("x1 = 0.0", "x1 = 1e150"), "initial.x1"),
        (so.replace("x2 = 0.0", "x2 = -2e6"), "initial.x2"),
        (so.replace("\ne = 1.0", "\ne = 1e300"), "initial.e"),
        (so.replacen("amplitude = 1.0", "amplitude = 1e300", 1), "segment[0].x1c"),
        (so.replacen("omega = 1.0", "omega = 1e9", 1), "segment[0].x1c.omega"),
        (yaw.replace("amplitude = 0.5", "amplitude = 1e10"), "command.psi_c"),
        (so.replace("model_error = 0.0", "model_error = 1e20"), "plant.model_error"),
        (yaw.replace("psi = 0.0", "psi = 1e20"), "initial.psi"),
        (yaw.replace("r = 0.25", "r = 1e300"), "initial.r"),
        (
            pool.replace("centre_depth = 11.58", "centre_depth = 1e308"),
            "surfaces.pool.centre_depth",
        ),
        (
            pool.replace("half_length = 45.72", "half_length = 1e300"),
            "surfaces.pool.half_length",
        ),
        (
            pool.replace("centre = [0.0, 0.0]", "centre = [0.0, -1e200]"),
            "surfaces.pool.centre[1]",
        ),
        (hull("draft = 1e300"), "surfaces.pool.draft"),
        (hull("beam = 1e300"), "surfaces.pool.beam"),
    ];
    for (text, field) in cases {
        let e = parse_scenario_with(&text, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.reason.contains("beyond the physical bound"), "{e}");
    }
    for text in [
        so.replace("x1 = 0.0", "x1 = 1e6"),
        yaw.replace("psi = 0.0", "psi = 6.28"),
        pool.replace("centre_depth = 11.58", "centre_depth = 11000.0"),
        hull("draft = 4.5"),
    ] {
        parse_scenario_with(&text, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    }
}

/// A vehicle file's numbers within the physical bound of their kind: a lever arm of 1e12 m,
/// a mass or drag of 1e300, an added mass of 1e308 kg (whose run overflowed and failed a
/// check, where the file is what is wrong) are refused by name before any run, for both
/// vehicles; the shipped files and numbers at a bound are read.
#[test]
fn huge_vehicle_numbers_are_refused_by_name() {
    let read = |f: &str| std::fs::read_to_string(format!("scenarios/{f}")).unwrap();
    let load = |scenario: &str, vehicle_file: &str, vehicle: String| {
        let files = vec![
            (vehicle_file.to_string(), vehicle),
            ("gains/paper.toml".to_string(), read("gains/paper.toml")),
            ("gains/bluerov2.toml".to_string(), read("gains/bluerov2.toml")),
        ];
        parse_scenario_with(&read(scenario), "v.toml", Files::Memory(&files))
    };
    let (auv, rov) = (read("vehicles/cetus2.toml"), read("vehicles/bluerov2_heavy.toml"));
    let auv_case = |from: &str, to: &str| load("auv_b2_attitude.toml", "vehicles/cetus2.toml", auv.replacen(from, to, 1));
    let rov_case = |from: &str, to: &str| load("bluerov2_survey.toml", "vehicles/bluerov2_heavy.toml", rov.replacen(from, to, 1));
    for (is_auv, from, to, field) in [
        (true, "lby = 0.17", "lby = 1e12", "vehicle.lby"),
        (true, "m = 117.02", "m = 1e300", "vehicle.m"),
        (true, "xuu = 105.16", "xuu = 1e300", "vehicle.xuu"),
        (true, "izz = 30.7391", "izz = 1e13", "vehicle.izz"),
        (true, "weight = 1156.0", "weight = 2e9", "vehicle.weight"),
        (false, "added_mass = [6.36,", "added_mass = [1e308,", "vehicle.added_mass[0]"),
        (false, "gravity = 9.82", "gravity = 1e5", "vehicle.gravity"),
        (false, "position = [0.156,", "position = [1e4,", "vehicle.thrusters[0].position[0]"),
    ] {
        assert!(if is_auv { &auv } else { &rov }.contains(from), "{from}");
        let e = if is_auv { auv_case(from, to) } else { rov_case(from, to) }.unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.reason.contains("beyond the physical bound"), "{e}");
    }
    auv_case("lby = 0.17", "lby = 1000.0").unwrap();
    rov_case("gravity = 9.82", "gravity = 100.0").unwrap();
    // the thrusters' [propulsion]: each number by name, and one form of it only
    for (from, to, field, reason) in [
        ("forward = 51.5", "forward = -51.5", "vehicle.propulsion.forward", "> 0"),
        (
            "reverse = 40.2",
            "reverse = 1e300",
            "vehicle.propulsion.reverse",
            "beyond the physical bound",
        ),
        (
            "time_constant = 0.1",
            "time_constant = -0.1",
            "vehicle.propulsion.time_constant",
            ">= 0",
        ),
        (
            "time_constant = 0.1",
            "time_constant = 0.001",
            "vehicle.propulsion.time_constant",
            "a time in ms?",
        ),
        (
            "time_constant = 0.1",
            "time_constant = nan",
            "vehicle.propulsion.time_constant",
            "finite",
        ),
        ("mass = 13.5", "mass = 13.5\nthrust_limit = 40.0", "vehicle", "not both"),
        ("[propulsion]", "[propulsion_]", "vehicle", "propulsion"),
    ] {
        assert!(rov.contains(from), "{from}");
        let e = rov_case(from, to).unwrap_err();
        assert!(e.field.starts_with(field), "{from} -> {to}: {e}");
        assert!(e.reason.contains(reason), "{from} -> {to}: {e}");
    }
    rov_case("time_constant = 0.1", "time_constant = 0.0").unwrap();
    // a step longer than the propellers' time constant, by name
    let files = vec![
        (
            "vehicles/bluerov2_heavy.toml".to_string(),
            rov.replacen("time_constant = 0.1", "time_constant = 0.05", 1),
        ),
        ("gains/bluerov2.toml".to_string(), read("gains/bluerov2.toml")),
    ];
    let scenario = read("bluerov2_survey.toml").replacen("\ndt = 0.01\n", "\ndt = 0.08\n", 1);
    let e = parse_scenario_with(&scenario, "v.toml", Files::Memory(&files)).unwrap_err();
    assert_eq!(e.field, "dt", "{e}");
    assert!(e.reason.contains("propellers' lag"), "{e}");
}

/// A named pipe where a file is expected (the scenario, the vehicle it reads, a gains file,
/// a certificate): refused at once, naming the file and saying what it is, never waited on.
/// (Before, each of these blocked forever on the pipe's open.)
#[cfg(unix)]
#[test]
fn a_named_pipe_is_refused_not_waited_on() {
    let dir = std::env::temp_dir().join(format!("cfbs-fifo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("vehicles")).unwrap();
    let pipe = dir.join("pipe.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&pipe)
        .arg(dir.join("vehicles/p.toml"))
        .status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let e = cfbs::input::read_text(&pipe).unwrap_err();
    assert!(e.to_string().contains("named pipe"), "{e}");
    let e = cfbs::load_scenario(&pipe).unwrap_err();
    assert!(e.to_string().contains("named pipe"), "{e}");
    let text = std::fs::read_to_string("scenarios/auv_triangle.toml")
        .unwrap()
        .replace("vehicles/cetus2.toml", "vehicles/p.toml")
        .replace("gains/paper.toml", "../../scenarios/gains/paper.toml");
    let e = parse_scenario_with(&text, "t.toml", Files::Folder(&dir)).unwrap_err();
    assert_eq!(e.field, "vehicle", "{e}");
    assert!(e.reason.contains("named pipe"), "{e}");
    let e = cfbs::Registry::builtin().read_gains(&pipe).unwrap_err();
    assert!(e.to_string().contains("named pipe"), "{e}");
    let e = cfbs::input::read_bytes(&dir).unwrap_err();
    assert!(e.to_string().contains("folder") || e.to_string().contains("directory"), "{e}");
    // a regular file reads as before
    assert!(cfbs::input::read_text(Path::new("scenarios/auv_triangle.toml")).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fixed-length vector with an entry too many or too few is refused, naming the field and
/// both lengths: before, serde read the first entries and dropped the rest in silence.
#[test]
fn a_vector_of_the_wrong_length_is_refused_not_cut() {
    let auv = read("scenarios/auv_triangle.toml");
    let e = parse(&auv.replacen("[initial]\n", "[initial]\nattitude = [0.0, 0.0, -90.0, 5.0]\n", 1)).unwrap_err();
    assert_eq!(e.field, "initial.attitude", "{e}");
    assert!(e.reason.contains("invalid length 4") && e.reason.contains("exactly 3"), "{e}");
    let e = parse(&auv.replacen(
        "integral_errors = [0.02, 0.02, 0.005, 0.005, 0.005]",
        "integral_errors = [0.02, 0.02, 0.005, 0.005]",
        1,
    ))
    .unwrap_err();
    assert_eq!(e.field, "initial.integral_errors", "{e}");
    let nav = read("scenarios/auv_triangle_nav.toml");
    let e = parse(&nav.replacen("[40.0, 25.0, 3.0], [-40.0", "[40.0, 25.0, 3.0, 4.0], [-40.0", 1)).unwrap_err();
    assert!(e.field.contains("transponders"), "{e}");
    let rov = read("scenarios/bluerov2_survey.toml");
    let e = parse(&rov.replacen(
        "pose_deg = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]",
        "pose_deg = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0]",
        1,
    ))
    .unwrap_err();
    assert!(e.field.ends_with("pose_deg"), "{e}");
    let vehicle =
        read("scenarios/vehicles/bluerov2_heavy.toml").replacen("inertia = [0.26, 0.23, 0.37]", "inertia = [0.26, 0.23, 0.37, 1.0]", 1);
    let files = vec![
        ("vehicles/bluerov2_heavy.toml".to_string(), vehicle),
        ("gains/bluerov2.toml".to_string(), read("scenarios/gains/bluerov2.toml")),
    ];
    let e = parse_scenario_with(&rov, "v.toml", Files::Memory(&files)).unwrap_err();
    assert!(e.field.contains("inertia"), "{e}");
    // the right lengths read as before
    assert!(parse(&auv).is_ok() && parse(&nav).is_ok() && parse(&rov).is_ok());
}

/// Every table of every shipped scenario, given as an array instead (`dvl = []`,
/// `planner = [5.0]`), is refused naming that table: serde's structs would read an array
/// field by field, so `[]` was every default and a short array the first fields. Built from
/// the files themselves, so a table added to a schema is covered by construction.
#[test]
fn a_table_given_as_an_array_is_refused_by_name() {
    fn tables(v: &toml::Value, path: String, out: &mut Vec<String>) {
        match v {
            toml::Value::Table(t) => {
                if !path.is_empty() {
                    out.push(path.clone());
                }
                for (k, x) in t {
                    tables(x, if path.is_empty() { k.clone() } else { format!("{path}.{k}") }, out);
                }
            }
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    tables(x, format!("{path}[{i}]"), out);
                }
            }
            _ => {}
        }
    }
    fn replace(v: &mut toml::Value, path: &str, with: toml::Value) {
        let (head, rest) = match path.find(['.', '[']) {
            Some(0) => {
                let close = path.find(']').unwrap();
                let i: usize = path[1..close].parse().unwrap();
                let rest = path[close + 1..].trim_start_matches('.');
                let slot = &mut v.as_array_mut().unwrap()[i];
                return if rest.is_empty() { *slot = with } else { replace(slot, rest, with) };
            }
            Some(n) => (&path[..n], path[n..].trim_start_matches('.')),
            None => (path, ""),
        };
        let slot = v.as_table_mut().unwrap().get_mut(head).unwrap();
        if rest.is_empty() {
            *slot = with;
        } else {
            replace(slot, rest, with);
        }
    }
    let mut checked = 0;
    let mut shipped: Vec<_> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    shipped.sort();
    for file in shipped {
        let file = file.display().to_string();
        let text = std::fs::read_to_string(&file).unwrap();
        let doc: toml::Value = toml::from_str(&text).unwrap();
        let mut paths = Vec::new();
        tables(&doc, String::new(), &mut paths);
        for path in paths {
            for with in [toml::Value::Array(vec![]), toml::Value::Array(vec![toml::Value::Float(5.0)])] {
                let mut bad = doc.clone();
                replace(&mut bad, &path, with.clone());
                let body = toml::to_string(&bad).unwrap();
                let e = parse_scenario_with(&body, "t.toml", Files::Folder(Path::new("scenarios")))
                    .err()
                    .unwrap_or_else(|| panic!("{file}: {path} = {with} was accepted"));
                assert!(e.field.starts_with(&path), "{file}: {path} = {with}: {e}");
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked}");
}

/// Messages name the field the user wrote, the file it is in and the key at fault: a field
/// inside a tagged table (a surface's `half_length`), a command that is neither a number nor
/// a signal, a key given twice, a referenced file that is not the kind the field needs.
#[test]
fn messages_name_the_real_field_and_file() {
    let surface = read("scenarios/auv_surface.toml");
    let e = parse(&surface.replacen("half_length = 45.72", "half_length = \"abc\"", 1)).unwrap_err();
    assert_eq!(e.field, "surfaces.pool.half_length", "{e}");
    let e = parse(&surface.replacen("half_length = 45.72", "half_lenght = 45.72", 1)).unwrap_err();
    assert_eq!(e.field, "surfaces.pool.half_lenght", "{e}");
    assert!(e.reason.contains("unknown field"), "{e}");
    let auv = read("scenarios/auv_triangle.toml");
    let e = parse(&auv.replacen("depth = 1.5", "depth = \"deep\"", 1)).unwrap_err();
    assert_eq!(e.field, "segment[0].depth", "{e}");
    assert!(e.reason.contains("a number or a signal table"), "{e}");
    let e = parse(&auv.replacen("depth = 1.5", "depth = { kind = \"sine\", amplitude = \"x\", omega = 1.0 }", 1)).unwrap_err();
    assert!(e.field.starts_with("segment[0].depth"), "{e}");
    assert!(e.reason.contains("string \"x\""), "{e}");
    let e = parse(&auv.replacen("t_end = 400.0", "t_end = 400.0\nt_end = 300.0", 1)).unwrap_err();
    assert!(e.reason.contains("duplicate key at `t_end`"), "{e}");
    // a vehicle path naming the gains file, and one naming a file that is not TOML
    let e = parse(&auv.replacen("vehicles/cetus2.toml", "gains/paper.toml", 1)).unwrap_err();
    assert!(
        e.field.starts_with("vehicle.") && e.reason.contains("in \"gains/paper.toml\""),
        "{e}"
    );
    let e = parse(&auv.replacen("vehicles/cetus2.toml", "hulls/wigley_30m.stl", 1)).unwrap_err();
    assert_eq!(e.field, "vehicle", "{e}");
    assert!(e.reason.contains("wigley_30m.stl"), "{e}");
    let e = parse(&auv.replacen("gains/paper.toml", "vehicles/cetus2.toml", 1)).unwrap_err();
    assert!(
        e.field.starts_with("gains") && e.reason.contains("in \"vehicles/cetus2.toml\""),
        "{e}"
    );
}

/// `[planner]` may be left out, as docs/SCENARIOS.md says: its fields take their defaults
/// (the AUV's and the BlueROV2's dwell is their gains file's certified one); the
/// second-order example, whose gains give no dwell, names the field it needs.
#[test]
fn a_missing_planner_table_takes_its_defaults() {
    let without = |text: &str| -> String {
        let a = text.find("[planner]").expect("a [planner] table");
        let b = a + text[a..].find("\n[").expect("a table after it") + 1;
        format!("{}{}", &text[..a], &text[b..])
    };
    for file in ["scenarios/auv_triangle.toml", "scenarios/bluerov2_survey.toml"] {
        let text = without(&read(file));
        assert!(!text.contains("[planner]"));
        assert!(parse(&text).is_ok(), "{file}: {:?}", parse(&text).err());
    }
    let e = parse(&without(&read("scenarios/second_order_paper.toml"))).unwrap_err();
    assert_eq!(e.field, "planner.min_dwell", "{e}");
}
