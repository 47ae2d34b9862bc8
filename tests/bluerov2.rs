//! The BlueROV2 Heavy, added through its folder and one registry line: its survey passes
//! every check, in a current with a model error too; its certificate proves every claim
//! and is re-checked exactly; the structure the certificate is about is the one its closed
//! loop has; each built-in fault is caught by the check it names; and its files are read
//! with every field checked.

use cfbs::checks::Status;
use cfbs::fault::Fault;
use cfbs::report::RunVerdict;
use cfbs::scenario::Files;
use cfbs::system::Behavior;
use cfbs::vehicles::bluerov2::closed_loop::{RovBehavior, CLOCK, DIM};
use cfbs::vehicles::bluerov2::scenario::RovScenario;
use cfbs::{load_scenario, parse_scenario_with};
use std::path::Path;

const SURVEY: &str = "scenarios/bluerov2_survey.toml";
const FIELD: &str = "scenarios/bluerov2_survey_current.toml";

fn survey(file: &str) -> RovScenario {
    let scn = load_scenario(Path::new(file)).expect("the scenario reads");
    scn.get::<RovScenario>().expect("a BlueROV2 scenario").clone()
}

#[test]
fn the_survey_passes_every_check_and_flies_the_lawn_mower() {
    let scn = load_scenario(Path::new(SURVEY)).unwrap();
    let r = cfbs::run_scenario(&scn, SURVEY, &[], None).unwrap();
    assert_eq!(r.verdict, RunVerdict::Passed, "{}", r.markdown());
    assert_eq!(
        r.checks.len(),
        18,
        "every nominal and robust check and both proofs through the code, for both behaviors, and mission_outcome"
    );
    // the T200s lag: the nominal trace checks do not apply, and their robust counterparts
    // judge the run
    for c in &r.checks {
        let judged = matches!(c.name.as_str(), "lyapunov_trace" | "switching_nonincreasing");
        let want = if judged { Status::OutsideAssumptions } else { Status::Passed };
        assert_eq!(c.status, want, "{} {:?}: {}", c.name, c.behavior, c.summary);
    }
    assert_eq!(r.switches.len(), 8, "five station keeps and four lines");
    // the gains' saturation margins, found from the scenario's vehicle file, cover it
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("saturation margins") && n.contains("inside, so its nominal loop never asks")),
        "{:?}",
        r.notes
    );
    let m = r.mission.as_ref().unwrap();
    assert_eq!(m.arrivals.len(), 4);
    assert!((m.final_depth - 3.0).abs() < 0.05, "final depth {}", m.final_depth);
    assert!(m.peak_thrust_pct.iter().all(|p| *p < 100.0), "{:?}", m.peak_thrust_pct);
    let track = &m.tracking["track"];
    assert!(
        track[&cfbs::outcome::Signal::Horizontal].max < 0.05,
        "{:?}",
        track[&cfbs::outcome::Signal::Horizontal]
    );
}

/// The second parameter set, C. Wu's 2018 identification (`bluerov2_heavy_wu2018.toml`):
/// the survey flies it with the same gains and passes every check, on a plant that is not
/// von Benzon's (lighter, ten times less damped in heave, so it moves differently).
#[test]
fn the_survey_flies_wu_s_parameter_set_too() {
    let text = std::fs::read_to_string(SURVEY)
        .unwrap()
        .replacen("vehicles/bluerov2_heavy.toml", "vehicles/bluerov2_heavy_wu2018.toml", 1);
    assert!(text.contains("bluerov2_heavy_wu2018.toml"));
    let wu = parse_scenario_with(&text, "wu.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    let benzon = load_scenario(Path::new(SURVEY)).unwrap();
    let params = |s: &cfbs::Scenario| s.get::<RovScenario>().unwrap().mission.system.plant.params.clone();
    let (a, b) = (params(&wu), params(&benzon));
    assert_eq!((a.mass, a.linear_drag[2], a.quadratic_drag[2]), (11.5, 5.18, 36.99));
    assert!(b.linear_drag[2] / a.linear_drag[2] > 6.0);
    let r = cfbs::run_scenario(&wu, "wu.toml", &[], None).unwrap();
    assert_eq!(r.verdict, RunVerdict::Passed, "{}", r.markdown());
    let v = |s: &cfbs::Scenario| {
        let m = &s.get::<RovScenario>().unwrap().mission;
        let t = m.simulate().unwrap();
        t.state(t.len() / 3).to_vec()
    };
    assert_ne!(v(&wu), v(&benzon), "the two plants fly differently");
}

#[test]
fn in_a_current_with_a_model_error_the_robust_checks_judge_it() {
    let scn = load_scenario(Path::new(FIELD)).unwrap();
    let r = cfbs::run_scenario(&scn, FIELD, &[], None).unwrap();
    // every stability claim holds, but the certified bounds are wider than the mission's
    // default tolerances: not verified, and mission_outcome says by how much
    assert_eq!(r.verdict, RunVerdict::NotVerified, "{}", r.markdown());
    let others: Vec<_> = r.checks.iter().filter(|c| c.name != "mission_outcome").cloned().collect();
    assert_eq!(RunVerdict::of(&others), RunVerdict::Passed, "{}", r.markdown());
    let outcome = r.checks.iter().find(|c| c.name == "mission_outcome").unwrap();
    assert_eq!(outcome.status, Status::OutsideAssumptions, "{}", outcome.summary);
    assert!(outcome.summary.contains("x the tolerance"), "{}", outcome.summary);
    let by = |name: &str| r.checks.iter().filter(move |c| c.name == name).collect::<Vec<_>>();
    for c in by("iss_trace")
        .into_iter()
        .chain(by("disturbance_budget"))
        .chain(by("lyapunov_derivative"))
    {
        assert_eq!(c.status, Status::Passed, "{}: {}", c.name, c.summary);
    }
    for c in by("lyapunov_trace") {
        assert_eq!(c.status, Status::OutsideAssumptions);
        assert_eq!(c.covered_by.map(|x| x.to_string()).as_deref(), Some("iss_trace"));
    }
}

#[test]
fn each_fault_is_caught_by_the_check_it_names() {
    let scn = load_scenario(Path::new(SURVEY)).unwrap();
    for f in Fault::ALL {
        if matches!(f, Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam) {
            // defects of a navigation filter: this vehicle runs on its true state
            let e = cfbs::run_scenario(&scn, SURVEY, &[f], None).unwrap_err();
            assert!(e.to_string().contains("navigation filter"), "{e}");
            continue;
        }
        let r = cfbs::run_scenario(&scn, SURVEY, &[f], None).unwrap();
        assert_eq!(r.verdict, RunVerdict::Failed, "{f}");
        assert!(
            r.checks.iter().any(|c| c.fails() && c.name == f.caught_by()),
            "{f} must fail {}: {:?}",
            f.caught_by(),
            r.checks.iter().filter(|c| c.fails()).map(|c| c.name).collect::<Vec<_>>()
        );
    }
}

#[test]
fn the_certificate_proves_every_claim_and_is_rechecked_exactly() {
    let gains = cfbs::Registry::builtin()
        .read_gains(Path::new("scenarios/gains/bluerov2.toml"))
        .unwrap();
    let cert = cfbs::Registry::builtin().certify(&gains);
    cert.assert_proved();
    assert_eq!(
        cert.claims.len(),
        24,
        "per behavior: structure, six integral loops, error rate, dissipation; switching; zeno; per behavior its two claims through the code"
    );
    let report = cfbs::Registry::builtin().check(&cert, Some(&gains));
    assert!(report.passed(), "{:?}", report.problems);
    // the built-in derivations know it; the kernel with another vehicle's alone does not:
    // it says which table it cannot read
    assert!(cfbs::certify::check(&cert, None).passed());
    let r = cfbs::kernel::certificate::check_with(&cert, None, &[&cfbs::derivations::auv::Auv]);
    assert!(r.problems.iter().any(|p| p.at == "gains.bluerov2"), "{:?}", r.problems);
    // a gain changed with its hash recomputed: the claims derived from it are not these
    let mut tampered = cert.clone();
    tampered.gains["bluerov2"]["track"]["k2"][0] = serde_json::json!("9");
    tampered.gains_sha256 = cfbs::kernel::gains::sha256_hex(&tampered.gains);
    let r = cfbs::Registry::builtin().check(&tampered, None);
    assert!(r.problems.iter().any(|p| p.reason.contains("derived")), "{:?}", r.problems);
    // the run's robust certificates are the same inequalities, from the loop it flies
    let sys = &survey(SURVEY).mission.system;
    let certs = cfbs::certify::robust_certificates(sys);
    assert!(certs.iter().all(Option::is_some));
}

#[test]
fn both_behaviors_have_the_structure_their_certificate_is_about() {
    let s = survey(SURVEY);
    let mut sys = s.mission.system.clone();
    sys.plant.params.propulsion = cfbs::vehicles::bluerov2::propulsion::Propulsion::Ideal;
    for (seg, b) in [(0, RovBehavior::Station), (1, RovBehavior::Track)] {
        let mode = &s.mission.planner.segments[seg].mode;
        let mut seed = 11 + b.index() as u64;
        for _ in 0..200 {
            let mut z: Vec<f64> = (0..DIM).map(|_| 0.5 * lcg(&mut seed)).collect();
            z[5] *= 6.0; // any heading
            z[CLOCK] = 3.0 * (1.0 + lcg(&mut seed)); // the leg's clock
            let w = structure_residual(&sys, b, mode, &z);
            assert!(w < 1e-12, "{b:?}: {w:e}");
        }
        // and a wrong structure is told apart: the backstepping term dropped
        let mut broken = sys.clone();
        broken.controller.drop_backstepping = true;
        let z: Vec<f64> = (0..DIM).map(|_| 0.3 * lcg(&mut seed)).collect();
        assert!(structure_residual(&broken, b, mode, &z) > 1e-6, "{b:?}");
    }
}

#[test]
fn the_vehicle_s_allocation_spans_every_wrench_and_the_plant_is_fossen_s() {
    let s = survey(SURVEY);
    let p = &s.mission.system.plant.params;
    let b = p.allocation();
    let inv = cfbs::vehicles::bluerov2::controller::allocation_inverse(&b).unwrap();
    assert!(((b * inv.rounded) - nalgebra::SMatrix::<f64, 6, 6>::identity()).amax() < 1e-12);
    // exactly: the pseudo-inverse of the rationals the entries stand for
    for i in 0..6 {
        for k in 0..6 {
            let e: cfbs::kernel::rational::Q = (0..8)
                .map(|j| cfbs::proof::constant::reading(b[(i, j)]).unwrap() * &inv.exact[j + 8 * k])
                .sum();
            assert_eq!(e, cfbs::kernel::rational::Q::from_integer(i32::from(i == k).into()), "({i}, {k})");
        }
    }
    // at rest and level, with W > B, the vehicle sinks: z'' = (W - B) / (m + Z_w')
    let mut z = vec![0.0; DIM];
    let mut out = [0.0; 12];
    s.mission
        .system
        .plant
        .derivative(&z[..6], &z[6..12], &nalgebra::SVector::zeros(), [0.0; 3], &mut out);
    let (w, buoy) = p.weight_buoyancy();
    assert!((out[8] - (w - buoy) / (p.mass + p.added_mass[2])).abs() < 1e-12);
    // rolled, the buoyancy above the origin rights it: p' < 0 for phi > 0
    z[3] = 0.2;
    s.mission
        .system
        .plant
        .derivative(&z[..6], &z[6..12], &nalgebra::SVector::zeros(), [0.0; 3], &mut out);
    assert!(out[9] < 0.0, "restoring roll moment, p' = {}", out[9]);
    // the Coriolis forces do no work: nu^T C(nu) nu = 0 at any velocity
    let nu = [0.3, -0.2, 0.1, 0.2, -0.1, 0.3];
    let eta = [0.0; 6];
    let h = cfbs::vehicles::bluerov2::plant::hydrodynamics(
        &cfbs::vehicles::bluerov2::plant::RovParams {
            linear_drag: [0.0; 6],
            quadratic_drag: [0.0; 6],
            buoyancy_centre: [0.0; 3],
            volume: p.mass / p.density,
            ..p.clone()
        },
        &eta,
        &nu,
    );
    let work: f64 = h.iter().zip(&nu).map(|(a, b)| a * b).sum();
    assert!(work.abs() < 1e-12, "{work}");
}

#[test]
fn bad_bluerov2_files_name_their_field() {
    let dir = Path::new("scenarios");
    let text = std::fs::read_to_string(SURVEY).unwrap();
    let parse = |t: &str| parse_scenario_with(t, "bad.toml", Files::Folder(dir)).map(|_| ()).unwrap_err();
    let e = parse(&text.replace("speed = 0.3", "speed = -0.3"));
    assert_eq!(e.field, "segment[1].speed");
    let e = parse(&text.replace(
        "[initial]\npose_deg = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]",
        "[initial]\npose_deg = [0.0, 0.0, 2.0, 45.0, 0.0, 0.0]",
    ));
    assert_eq!(e.field, "initial.pose_deg[3]");
    assert!(e.reason.contains("envelope"));
    let e = parse(&text.replace(
        "behavior = \"track\"\nto = [20.0, 0.0, 2.0]",
        "behavior = \"hover\"\nto = [20.0, 0.0, 2.0]",
    ));
    assert_eq!(e.field, "segment[1].behavior");
    let e = parse(&text.replace("gains/bluerov2.toml", "gains/paper.toml"));
    assert!(e.field.starts_with("gains") && e.reason.contains("missing"), "{e:?}");
    let e = parse(&text.replace("vehicles/bluerov2_heavy.toml", "vehicles/none.toml"));
    assert_eq!(e.field, "vehicle");
    let e = parse(&text.replace("dt = 0.01", "dt = nan"));
    assert!(e.field == "dt" || e.reason.contains("nan"), "{e:?}");
    // a gains file with a gain that is not positive
    let g = cfbs::Registry::builtin()
        .parse_gains(
            &std::fs::read_to_string("scenarios/gains/bluerov2.toml")
                .unwrap()
                .replace("ki = [1.0, 1.0, 1.0, 2.0, 2.0, 1.5]", "ki = [1.0, 0.0, 1.0, 2.0, 2.0, 1.5]"),
        )
        .unwrap_err();
    assert_eq!(g.field, "bluerov2.ki[1]");
}

#[path = "common/mutate.rs"]
mod mutate;
use mutate::mutate;

mod structured;
use structured::{lcg, structure_residual};

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 120, ..Default::default() })]

    /// A mutated scenario, vehicle or gains file is refused by field, or read and flown (2 s)
    /// without a panic.
    #[test]
    fn mutated_bluerov2_files_are_refused_by_name_or_flown(which in 0usize..3, line in 0usize..80, value in 0usize..20) {
        let read = |p: &str| std::fs::read_to_string(p).unwrap();
        let (mut scn, mut vehicle, mut gains) = (
            read(SURVEY).replace("t_end = 260.0", "t_end = 2.0"),
            read("scenarios/vehicles/bluerov2_heavy.toml"),
            read("scenarios/gains/bluerov2.toml"),
        );
        match which {
            0 => scn = mutate(&scn, line, value),
            1 => vehicle = mutate(&vehicle, line, value),
            _ => gains = mutate(&gains, line, value),
        }
        let files = vec![
            ("vehicles/bluerov2_heavy.toml".to_string(), vehicle),
            ("gains/bluerov2.toml".to_string(), gains.clone()),
        ];
        match parse_scenario_with(&scn, "fuzz.toml", Files::Memory(&files)) {
            Err(e) => proptest::prop_assert!(!e.field.is_empty() && !e.reason.is_empty(), "{e:?}"),
            Ok(s) => {
                let r = cfbs::run_scenario(&s, "fuzz.toml", &[], None).unwrap();
                proptest::prop_assert!(!r.checks.is_empty());
            }
        }
        if let Err(e) = cfbs::Registry::builtin().parse_gains(&gains) {
            proptest::prop_assert!(!e.field.is_empty() && !e.reason.is_empty(), "{e:?}");
        }
    }
}

#[test]
fn a_vehicle_that_cannot_push_every_way_is_refused() {
    let vehicle = std::fs::read_to_string("scenarios/vehicles/bluerov2_heavy.toml").unwrap();
    // every vertical thruster on the centre line: no roll moment, the allocation has rank 5
    let flat = vehicle
        .replace("position = [0.12, 0.218, 0.0]", "position = [0.12, 0.0, 0.0]")
        .replace("position = [0.12, -0.218, 0.0]", "position = [0.12, 0.0, 0.0]")
        .replace("position = [-0.12, 0.218, 0.0]", "position = [-0.12, 0.0, 0.0]")
        .replace("position = [-0.12, -0.218, 0.0]", "position = [-0.12, 0.0, 0.0]")
        .replace("position = [0.156, 0.111, 0.085]", "position = [0.156, 0.111, 0.0]")
        .replace("position = [0.156, -0.111, 0.085]", "position = [0.156, -0.111, 0.0]")
        .replace("position = [-0.156, 0.111, 0.085]", "position = [-0.156, 0.111, 0.0]")
        .replace("position = [-0.156, -0.111, 0.085]", "position = [-0.156, -0.111, 0.0]");
    let scn = std::fs::read_to_string(SURVEY).unwrap();
    let files = vec![
        ("vehicles/bluerov2_heavy.toml".to_string(), flat),
        (
            "gains/bluerov2.toml".to_string(),
            std::fs::read_to_string("scenarios/gains/bluerov2.toml").unwrap(),
        ),
    ];
    let e = parse_scenario_with(&scn, "flat.toml", Files::Memory(&files)).unwrap_err();
    assert_eq!(e.field, "vehicle.thrusters");
    assert!(e.reason.contains("rank"), "{e:?}");
    // a direction that is not a unit vector
    let files = vec![
        (
            "vehicles/bluerov2_heavy.toml".to_string(),
            vehicle.replacen("direction = [0.0, 0.0, 1.0]", "direction = [0.0, 0.0, 2.0]", 1),
        ),
        (
            "gains/bluerov2.toml".to_string(),
            std::fs::read_to_string("scenarios/gains/bluerov2.toml").unwrap(),
        ),
    ];
    let e = parse_scenario_with(&scn, "long.toml", Files::Memory(&files)).unwrap_err();
    assert_eq!(e.field, "vehicle.thrusters[4].direction");
}

fn campaign_text(missions: u64) -> String {
    std::fs::read_to_string("scenarios/campaigns/bluerov2_random.toml")
        .unwrap()
        .replace("missions = 100", &format!("missions = {missions}"))
}

#[test]
fn a_bluerov2_campaign_runs_through_the_registry_and_catches_its_faults() {
    let dir = Path::new("scenarios/campaigns");
    let c = cfbs::Registry::builtin()
        .parse_campaign(&campaign_text(24), Files::Folder(dir))
        .unwrap();
    let outcome = c.run(&cfbs::campaign::Options::default()).unwrap();
    let v = &outcome.summary.verdicts;
    assert_eq!(outcome.summary.missions, 24);
    // no stability check fails; a mission may fail only what happened to the vehicle
    for f in outcome.summary.failures.iter().filter(|f| f.reason.starts_with("failed")) {
        assert!(f.reason.starts_with("failed mission_outcome ("), "{f:?}");
    }
    assert!(v.failed <= 3, "{:?}", outcome.summary.failures);
    // (most of the rest are not verified: their certified bounds are wider than the default
    // tolerances)
    assert!(v.passed >= 6, "{v:?}");
    // a planted defect is caught in every mission it changes
    let opts = cfbs::campaign::Options {
        faults: vec![Fault::DropBackstepping],
        ..Default::default()
    };
    let f = c.run(&opts).unwrap();
    let d = f.summary.detection.as_ref().unwrap();
    assert!(d.affected > 0 && d.caught == d.affected, "{d:?}");
    // the same file's missions are the same missions
    let again = cfbs::Registry::builtin()
        .parse_campaign(&campaign_text(24), Files::Folder(dir))
        .unwrap()
        .run(&Default::default())
        .unwrap();
    assert_eq!(
        serde_json::to_string(&again.summary).unwrap(),
        serde_json::to_string(&outcome.summary).unwrap()
    );
}

#[test]
fn a_bad_bluerov2_campaign_file_names_its_field() {
    let dir = Path::new("scenarios/campaigns");
    let parse = |t: String| {
        cfbs::Registry::builtin()
            .parse_campaign(&t, Files::Folder(dir))
            .map(|_| ())
            .unwrap_err()
    };
    let text = campaign_text(10);
    assert_eq!(parse(text.replace("count = [1, 5]", "count = [0, 5]")).field, "legs.count");
    assert_eq!(parse(text.replace("station = 1.0", "station = 1e308")).field, "legs.station");
    assert_eq!(parse(text.replace("speed = [0.1, 0.5]", "speed = [0.1, 5.0]")).field, "legs.speed");
    assert_eq!(parse(text.replace("current = 0.33", "current = 1.5")).field, "environment.current");
    assert_eq!(parse(text.replace("example = \"bluerov2\"", "example = \"rov9\"")).field, "example");
    assert!(parse(text.replace("z = [1.0, 10.0]", "z = [1.0, nan]")).field.starts_with("legs.z"));
    assert_eq!(parse(text.replace("../gains/bluerov2.toml", "../gains/none.toml")).field, "gains");
    assert_eq!(parse(format!("{text}\n[surface]\nkind = \"bowl\"\n")).field, "surface");
    assert_eq!(
        parse(text.replace("current_speed = [0.0, 0.15]", "current_speed = [0.0, 9.0]")).field,
        "environment.current_speed"
    );
}

const GAINS: &str = "scenarios/gains/bluerov2.toml";
const VEHICLE: &str = "scenarios/vehicles/bluerov2_heavy.toml";

/// The gains with the shipped vehicle written into their saturation margins, and the
/// certificate of them.
fn with_margins(gains_text: &str) -> (cfbs::certify::Gains, cfbs::certify::Certificate) {
    let reg = cfbs::Registry::builtin();
    let g = reg.with_vehicle(&reg.parse_gains(gains_text).unwrap(), Path::new(VEHICLE)).unwrap();
    let cert = reg.certify(&g);
    (g, cert)
}

#[test]
fn the_saturation_margins_are_certified_with_the_vehicle_and_rechecked_exactly() {
    let text = std::fs::read_to_string(GAINS).unwrap();
    let (g, cert) = with_margins(&text);
    cert.assert_proved();
    assert_eq!(cert.claims.len(), 26, "the 24 claims and a saturation margin per behavior");
    let reg = cfbs::Registry::builtin();
    let report = reg.check(&cert, Some(&g));
    assert!(report.passed(), "{:?}", report.problems);
    for b in ["station", "track"] {
        let c = cert.claim(&format!("bluerov2/{b}/saturation-margin")).expect("the margin claim");
        assert!(c.detail.contains("the least room is"), "{}", c.detail);
    }
    // against the gains file alone, the certificate is about other gains (the vehicle is
    // part of what is certified)
    let alone = reg.read_gains(Path::new(GAINS)).unwrap();
    assert!(!reg.check(&cert, Some(&alone)).passed());
    // a vehicle number changed with the hash recomputed: the bounds derived are not these
    let mut tampered = cert.clone();
    tampered.gains["bluerov2"]["saturation"]["vehicle"]["propulsion"]["reverse"] = serde_json::json!("60");
    tampered.gains_sha256 = cfbs::kernel::gains::sha256_hex(&tampered.gains);
    let r = reg.check(&tampered, None);
    assert!(
        r.problems
            .iter()
            .any(|p| p.at.ends_with("saturation-margin") && p.reason.contains("derived")),
        "{:?}",
        r.problems
    );
    // a bound edited in the file: refused, the kernel derives its own
    let mut edited = cert.clone();
    let k = edited.claims.iter().position(|c| c.kind == "saturation-margin").unwrap();
    edited.claims[k].derived["actuators"][0]["fixed"][1] = serde_json::json!("1");
    assert!(reg.check(&edited, None).problems.iter().any(|p| p.reason.contains("derived")));
    // the margin claims take no evidence
    let mut padded = cert.clone();
    padded.claims[k].evidence = serde_json::json!({"alpha": "1"});
    assert!(!reg.check(&padded, None).passed());
}

#[test]
fn velocity_limits_the_thrusters_cannot_realize_leave_the_margins_undecided() {
    // 0.6 m/s in surge and sway together: quadratic drag alone asks about 54 N of a
    // horizontal thruster, beyond its 51.5 N forward and 40.2 N reverse
    let text = std::fs::read_to_string(GAINS).unwrap().replace(
        "{ wn = 8.0, zeta = 0.9, limit = 0.35, rate = 0.3 }",
        "{ wn = 8.0, zeta = 0.9, limit = 0.6, rate = 0.5 }",
    );
    let (_, cert) = with_margins(&text);
    let c = cert.claim("bluerov2/track/saturation-margin").unwrap();
    assert_eq!(c.verdict, cfbs::certify::Verdict::Undecided, "{}", c.detail);
    assert!(c.detail.contains("may be asked") && c.detail.contains("T1"), "{}", c.detail);
    // so does a velocity loop ten times as stiff, at the shipped limits
    let stiff = std::fs::read_to_string(GAINS)
        .unwrap()
        .replace("k2 = [3.0, 3.0, 3.0, 4.0, 4.0, 4.0]", "k2 = [30.0, 30.0, 30.0, 40.0, 40.0, 40.0]");
    let (_, cert) = with_margins(&stiff);
    assert_eq!(
        cert.claim("bluerov2/track/saturation-margin").unwrap().verdict,
        cfbs::certify::Verdict::Undecided
    );
    assert_eq!(
        cert.claim("bluerov2/station/saturation-margin").unwrap().verdict,
        cfbs::certify::Verdict::Proved
    );
    // a velocity filter without a rate limit bounds no command: named
    let unlimited = std::fs::read_to_string(GAINS).unwrap().replacen(
        "{ wn = 8.0, zeta = 0.9, limit = 0.3, rate = 0.3 }",
        "{ wn = 8.0, zeta = 0.9, limit = 0.3 }",
        1,
    );
    let reg = cfbs::Registry::builtin();
    let e = reg
        .with_vehicle(&reg.parse_gains(&unlimited).unwrap(), Path::new(VEHICLE))
        .unwrap_err();
    assert!(e.to_string().contains("bluerov2.filters.velocity[2]"), "{e}");
    // a vehicle with nowhere to go, or two
    let none = std::fs::read_to_string(GAINS)
        .unwrap()
        .replace("[bluerov2.saturation]\nlevel = 0.001\n", "");
    let e = reg.with_vehicle(&reg.parse_gains(&none).unwrap(), Path::new(VEHICLE)).unwrap_err();
    assert!(e.to_string().contains("in 0 tables"), "{e}");
    let e = reg
        .with_vehicle(&reg.parse_gains(&text).unwrap(), Path::new("scenarios/vehicles/missing.toml"))
        .unwrap_err();
    assert!(e.to_string().contains("missing.toml"), "{e}");
    // a vehicle the simulator would refuse is refused here too, by its field
    let dir = std::env::temp_dir().join(format!("cfbs-margins-vehicle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("negative_added_mass.toml");
    let vehicle = std::fs::read_to_string(VEHICLE).unwrap();
    std::fs::write(&bad, vehicle.replace("added_mass = [6.36,", "added_mass = [-6.36,")).unwrap();
    let e = reg.with_vehicle(&reg.parse_gains(&text).unwrap(), &bad).unwrap_err();
    assert!(e.to_string().contains("saturation.vehicle.added_mass[0]"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The certified bounds hold the controller's own code: at states drawn on the level set's
/// boundary, with every velocity command at a corner of its limits (overshoot included)
/// moving at its rate limit and the attitude anywhere in the envelope, every thrust the
/// code asks is within the bound the margin claim certifies.
#[test]
fn the_controller_s_own_thrusts_stay_within_the_certified_bounds() {
    use cfbs::vehicles::bluerov2::controller::CtlState;
    let text = std::fs::read_to_string(GAINS).unwrap();
    let (_, cert) = with_margins(&text);
    let ctl = &survey(SURVEY).mission.system.controller;
    let f = |v: &serde_json::Value| cfbs::kernel::rational::to_f64(&cfbs::kernel::rational::parse(v.as_str().unwrap()).unwrap());
    let mut seed = 0x5eed_u64;
    let mut uniform = move || 0.5 * (lcg(&mut seed) + 1.0);
    let mut closest = 0.0_f64;
    for (b, name) in ["station", "track"].iter().enumerate() {
        let claim = cert.claim(&format!("bluerov2/{name}/saturation-margin")).unwrap();
        let level = f(&claim.derived["level"]);
        let bounds: Vec<(f64, f64)> = claim.derived["actuators"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                let err = (2.0 * level * f(&a["gain"])).sqrt();
                (f(&a["fixed"][0]) - err, f(&a["fixed"][1]) + err)
            })
            .collect();
        let g = &ctl.gains[b];
        for _ in 0..4000 {
            let sign = |x: f64| if x < 0.5 { -1.0 } else { 1.0 };
            let corner = |k: usize, u: f64| {
                let fl = &ctl.filters.velocity[k];
                let (limit, rate) = (fl.limits().magnitude.unwrap().1, fl.limits().rate.unwrap());
                sign(u) * (limit + rate / (2.0 * fl.zeta() * fl.wn()))
            };
            let nu_c: [f64; 6] = std::array::from_fn(|k| corner(k, uniform()));
            let nu_c_rate: [f64; 6] = std::array::from_fn(|k| sign(uniform()) * ctl.filters.velocity[k].limits().rate.unwrap());
            // a direction of (nub, z2, e) scaled to V = level
            let x: Vec<f64> = (0..18).map(|_| uniform() - 0.5).collect();
            let v = 0.5
                * (0..6)
                    .map(|k| x[k] * x[k] + g.p2[k] * x[6 + k] * x[6 + k] + g.p2[k] * g.ki[k] * x[12 + k] * x[12 + k])
                    .sum::<f64>();
            let s = (level / v).sqrt();
            let eta: [f64; 6] = std::array::from_fn(|k| match k {
                3 | 4 => (uniform() - 0.5) * 2.0 * 29.9_f64.to_radians(),
                5 => (uniform() - 0.5) * 6.0,
                _ => uniform() * 10.0,
            });
            let xi: [f64; 6] = std::array::from_fn(|_| uniform() - 0.5);
            let nu: [f64; 6] = std::array::from_fn(|k| nu_c[k] + s * x[6 + k]);
            let c = CtlState {
                eta_c: std::array::from_fn(|k| eta[k] - s * x[k] - xi[k]),
                eta_c_rate: [0.0; 6],
                nu_c,
                nu_c_rate,
                xi,
                e: std::array::from_fn(|k| s * x[12 + k]),
            };
            assert!((ctl.lyapunov(b, &eta, &nu, &c) - level).abs() < 1e-12, "on the level set");
            let thrust = ctl.control(b, &eta, &nu, &c).thrust;
            for (i, (lo, hi)) in bounds.iter().enumerate() {
                let t = thrust[i];
                assert!(*lo - 1e-9 <= t && t <= hi + 1e-9, "{name} T{}: {t} outside [{lo}, {hi}]", i + 1);
                closest = closest.max(if t > 0.0 { t / hi } else { t / lo });
            }
        }
    }
    // the bound is not far from what the code asks
    assert!(closest > 0.7, "the commands reach {:.0} % of the bound", 100.0 * closest);
}

/// `cfbs regress --vehicle`: velocity limits the thrusters cannot realize lose both
/// saturation margins, and that is a regression, though every other claim holds and the
/// survey flies.
#[test]
fn a_gain_change_that_loses_the_saturation_margins_regresses() {
    let dir = std::env::temp_dir().join(format!("cfbs-margins-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["gains", "vehicles"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    std::fs::copy(SURVEY, dir.join("bluerov2_survey.toml")).unwrap();
    std::fs::copy(VEHICLE, dir.join("vehicles/bluerov2_heavy.toml")).unwrap();
    let text = std::fs::read_to_string(GAINS).unwrap();
    std::fs::write(dir.join("gains/bluerov2.toml"), &text).unwrap();
    let wide = text.replace(
        "{ wn = 8.0, zeta = 0.9, limit = 0.35, rate = 0.3 }",
        "{ wn = 8.0, zeta = 0.9, limit = 0.6, rate = 0.5 }",
    );
    std::fs::write(dir.join("wide.toml"), wide).unwrap();
    let reg = cfbs::Registry::builtin();
    let r = cfbs::regress::regress_with(
        &reg,
        (&dir.join("gains/bluerov2.toml"), &dir.join("wide.toml")),
        Some(Path::new(VEHICLE)),
        &dir,
        cfbs::regress::Thresholds::default(),
        &mut |_, _, _| {},
    )
    .unwrap();
    let lost: Vec<&str> = r.claims.iter().filter(|c| c.lost).map(|c| c.id.as_str()).collect();
    assert_eq!(
        lost,
        ["bluerov2/station/saturation-margin", "bluerov2/track/saturation-margin"],
        "{}",
        r.markdown()
    );
    assert!(r.regressed);
    // without the vehicle there are no margins to lose
    let r = cfbs::regress::regress(
        &reg,
        &dir.join("gains/bluerov2.toml"),
        &dir.join("wide.toml"),
        &dir,
        cfbs::regress::Thresholds::default(),
        &mut |_, _, _| {},
    )
    .unwrap();
    assert!(r.claims.iter().all(|c| !c.lost), "{}", r.markdown());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `cfbs certify` of gains that state saturation margins, without their vehicle, says how
/// to certify them; with it, proves them.
#[test]
fn certify_without_the_vehicle_says_how_to_certify_the_margins() {
    let out = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_cfbs")).args(args).output().unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr),
        )
    };
    let (code, text) = out(&["certify", GAINS, "-o", "-"]);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("--vehicle FILE") && !text.contains("saturation-margin:"), "{text}");
    let (code, text) = out(&["certify", GAINS, "--vehicle", VEHICLE, "-o", "-"]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("bluerov2/track/saturation-margin") && !text.contains("--vehicle FILE"),
        "{text}"
    );
}
