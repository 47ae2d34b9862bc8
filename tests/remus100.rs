//! The REMUS 100, added through its folder and one registry line: its lawn-mower survey
//! passes every check, in a current too; its certificate proves every claim and is
//! re-checked exactly; the structure the certificate is about is the one its closed loop
//! has; each built-in fault is caught by the check it names; and its files are read with
//! every field checked.

use cfbs::checks::Status;
use cfbs::fault::Fault;
use cfbs::report::RunVerdict;
use cfbs::scenario::Files;
use cfbs::system::{Behavior, ClosedLoop, Structured};
use cfbs::vehicles::remus100::closed_loop::{RemusBehavior, ACT, DIM};
use cfbs::vehicles::remus100::scenario::RemusScenario;
use cfbs::{load_scenario, parse_scenario_with};
use std::path::Path;

mod structured;
use structured::{lcg, structure_residual};

const SURVEY: &str = "scenarios/remus100_survey.toml";
const FIELD: &str = "scenarios/remus100_survey_current.toml";

fn survey(file: &str) -> RemusScenario {
    let scn = load_scenario(Path::new(file)).expect("the scenario reads");
    scn.get::<RemusScenario>().expect("a REMUS 100 scenario").clone()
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
    // the rudder reaches its limit for a moment at the last corner: the nominal trace
    // checks it touches do not apply, and their robust counterparts judge the run
    for c in &r.checks {
        if c.status == Status::OutsideAssumptions {
            assert!(
                matches!(c.name.as_str(), "lyapunov_trace" | "switching_nonincreasing"),
                "{}",
                c.name
            );
            assert!(c.covered_by.is_some(), "{} {:?}", c.name, c.behavior);
        } else {
            assert_eq!(c.status, Status::Passed, "{} {:?}: {}", c.name, c.behavior, c.summary);
        }
    }
    assert!(r.mission.as_ref().unwrap().saturated_seconds < 2.0);
    assert_eq!(r.switches.len(), 4, "three lines and two turns");
    let m = r.mission.as_ref().unwrap();
    assert_eq!(m.arrivals.len(), 4);
    assert!(m.arrivals.iter().all(|a| a.distance <= 10.0), "{:?}", m.arrivals);
    assert!((m.final_depth - 8.0).abs() < 0.05, "final depth {}", m.final_depth);
    assert!(m.excursions.unreached.is_empty(), "{:?}", m.excursions.unreached);
    assert!(m.peak_thrust_pct[0] < 100.0, "the propeller below its largest revolutions");
    let line = &m.tracking["line"];
    assert!(
        line[&cfbs::outcome::Signal::Depth].max < 0.1,
        "{:?}",
        line[&cfbs::outcome::Signal::Depth]
    );
}

#[test]
fn in_a_current_the_robust_checks_judge_it_and_say_the_bounds_are_too_wide() {
    let scn = load_scenario(Path::new(FIELD)).unwrap();
    let r = cfbs::run_scenario(&scn, FIELD, &[], None).unwrap();
    // every stability claim holds and the vehicle flies the survey, but the certified
    // bounds are wider than the mission's tolerances: not verified, never passed
    assert_eq!(r.verdict, RunVerdict::NotVerified, "{}", r.markdown());
    let others: Vec<_> = r.checks.iter().filter(|c| c.name != "mission_outcome").cloned().collect();
    assert_eq!(RunVerdict::of(&others), RunVerdict::Passed, "{}", r.markdown());
    let outcome = r.checks.iter().find(|c| c.name == "mission_outcome").unwrap();
    assert_eq!(outcome.status, Status::OutsideAssumptions, "{}", outcome.summary);
    assert!(outcome.summary.contains("x the tolerance"), "{}", outcome.summary);
    assert!(r.mission.as_ref().unwrap().excursions.unreached.is_empty());
}

#[test]
fn each_fault_is_caught_by_the_check_it_names() {
    let scn = load_scenario(Path::new(SURVEY)).unwrap();
    for f in Fault::ALL {
        if matches!(f, Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam) {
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
    let registry = cfbs::Registry::builtin();
    let gains = registry.read_gains(Path::new("scenarios/gains/remus100.toml")).unwrap();
    let cert = registry.certify(&gains);
    cert.assert_proved();
    assert_eq!(
        cert.claims.len(),
        18,
        "per behavior: structure, three integral loops, error rate, dissipation; switching; zeno; per behavior its two claims through the code"
    );
    let report = registry.check(&cert, Some(&gains));
    assert!(report.passed(), "{:?}", report.problems);
    assert!(cfbs::certify::check(&cert, None).passed());
    // the kernel with another vehicle's derivation alone cannot read it, and says which table
    let r = cfbs::kernel::certificate::check_with(&cert, None, &[&cfbs::derivations::auv::Auv]);
    assert!(r.problems.iter().any(|p| p.at == "gains.remus100"), "{:?}", r.problems);
    // a gain changed with its hash recomputed: the claims derived from it are not these
    let mut tampered = cert.clone();
    tampered.gains["remus100"]["turn"]["k"][3] = serde_json::json!("9");
    tampered.gains_sha256 = cfbs::kernel::gains::sha256_hex(&tampered.gains);
    let r = registry.check(&tampered, None);
    assert!(r.problems.iter().any(|p| p.reason.contains("derived")), "{:?}", r.problems);
    // and so is a widened envelope: the box is part of what the claims are about
    let mut wider = cert.clone();
    wider.gains["remus100"]["envelope"]["u"][0] = serde_json::json!("1/10");
    wider.gains_sha256 = cfbs::kernel::gains::sha256_hex(&wider.gains);
    assert!(!registry.check(&wider, None).passed());
    let sys = &survey(SURVEY).mission.system;
    assert!(cfbs::certify::robust_certificates(sys).iter().all(Option::is_some));
}

/// A state about the start of the survey with every chain and filter state moved at random.
fn random_state(s: &RemusScenario, seed: &mut u64) -> Vec<f64> {
    let scale = s.mission.system.perturbation_scale();
    let mut z = s.mission.initial.clone();
    for k in 0..DIM {
        z[k] += 3.0 * scale[k] * lcg(seed);
    }
    z[5] += 3.0 * lcg(seed); // any heading
    z[ACT + 2] = 900.0 + 300.0 * lcg(seed); // the propeller turning ahead
    z
}

#[test]
fn both_behaviors_have_the_structure_their_certificate_is_about() {
    let s = survey(SURVEY);
    let sys = s.mission.system.nominal();
    for (seg, b) in [(0, RemusBehavior::Line), (1, RemusBehavior::Turn)] {
        let mode = &s.mission.planner.segments[seg].mode;
        let mut seed = 17 + b.index() as u64;
        for _ in 0..200 {
            let z = random_state(&s, &mut seed);
            let w = structure_residual(&sys, b, mode, &z);
            assert!(w < 1e-9, "{b:?}: {w:e}");
        }
        // and a wrong structure is told apart: the backstepping terms dropped
        let mut broken = sys.clone();
        broken.controller.drop_backstepping = true;
        let z = random_state(&s, &mut seed);
        assert!(structure_residual(&broken, b, mode, &z) > 1e-6, "{b:?}");
    }
}

#[test]
fn bad_remus100_files_name_their_field() {
    let dir = Path::new("scenarios");
    let text = std::fs::read_to_string(SURVEY).unwrap();
    let parse = |t: &str| parse_scenario_with(t, "bad.toml", Files::Folder(dir)).map(|_| ()).unwrap_err();
    let e = parse(&text.replacen("behavior = \"turn\"", "behavior = \"loop\"", 1));
    assert_eq!(e.field, "segment[1].behavior", "{e}");
    let e = parse(&text.replacen("depth = 5.0", "depth = -5.0", 1));
    assert_eq!(e.field, "segment[0].depth", "{e}");
    let e = parse(&text.replacen("dt = 0.02", "dt = 0.2", 1));
    assert_eq!(e.field, "dt", "{e}");
    let e = parse(&text.replacen("to = [150.0, 80.0]", "to = [150.0, 4.0]", 1));
    assert_eq!(e.field, "segment[1].to", "{e}");
    let e = parse(&text.replacen("speed = 1.5\n", "speed = nan\n", 1));
    assert!(e.field.starts_with("initial.speed") || e.reason.contains("nan"), "{e}");
    // the vehicle file: each number by its field, in its file
    let vehicle = std::fs::read_to_string("scenarios/vehicles/remus100.toml").unwrap();
    let gains = std::fs::read_to_string("scenarios/gains/remus100.toml").unwrap();
    let with = |v: &str, g: &str| {
        let files = vec![
            ("vehicles/remus100.toml".to_string(), v.to_string()),
            ("gains/remus100.toml".to_string(), g.to_string()),
        ];
        parse_scenario_with(&text, "bad.toml", Files::Memory(&files))
            .map(|_| ())
            .unwrap_err()
    };
    let e = with(
        &vehicle.replacen("fin_time_constant = 0.1", "fin_time_constant = 100.0e3", 1),
        &gains,
    );
    assert!(e.field.contains("vehicle.fin_time_constant"), "{e}");
    let e = with(
        &vehicle.replacen("gravity_centre = [0.0, 0.0, 0.02]", "gravity_centre = [0.0, 0.0, -0.02]", 1),
        &gains,
    );
    assert!(e.field.contains("gravity_centre[2]"), "{e}");
    let e = with(&vehicle.replacen("max_rpm = 1525.0", "max_rpm = 1e308", 1), &gains);
    assert!(e.field.contains("propeller.max_rpm"), "{e}");
    // the gains file: the envelope's boxes
    let e = with(&vehicle, &gains.replacen("u = [1.0, 2.0]", "u = [2.0, 1.0]", 1));
    assert!(e.field.contains("remus100.envelope.u"), "{e}");
    let e = with(&vehicle, &gains.replacen("u = [1.0, 2.0]", "u = [0, 2.0]", 1));
    assert!(e.field.contains("remus100.envelope.u") && e.reason.contains("divides"), "{e}");
    let e = with(&vehicle, &gains.replacen("G_u_n = [0.0002, 0.001]\n", "", 1));
    assert!(e.field.contains("remus100.envelope.G_u_n") && e.reason.contains("missing"), "{e}");
    let e = with(&vehicle, &gains.replacen("G_u_n =", "G_u_m =", 1));
    assert!(e.field.contains("remus100.envelope.G_u_m"), "{e}");
    // a box of G that holds a singular matrix: the controller could not invert it
    let e = with(&vehicle, &gains.replacen("G_u_n = [0.0002, 0.001]", "G_u_n = [-0.0002, 0.001]", 1));
    assert!(
        e.field == "gains/remus100.toml: remus100.envelope" || e.field.ends_with("remus100.envelope"),
        "{e}"
    );
    assert!(e.reason.contains("singular"), "{e}");
}

/// A lawn-mower survey drawn from `seed`: its text.
fn drawn_survey(seed: &mut u64) -> String {
    let u = |s: &mut u64| 0.5 * (1.0 + lcg(s));
    let heading = std::f64::consts::TAU * u(seed);
    let (length, spacing) = (100.0 + 150.0 * u(seed), 70.0 + 50.0 * u(seed));
    let depth = 3.0 + 15.0 * u(seed);
    let speed = 1.2 + 0.6 * u(seed);
    let (s, c) = libm::sincos(heading);
    let at = |along: f64, across: f64| [along * c - across * s, along * s + across * c];
    let corners = [
        at(length, 0.0),
        at(length, spacing),
        at(0.0, spacing),
        at(0.0, 2.0 * spacing),
        at(length, 2.0 * spacing),
    ];
    let mut text = format!(
        "example = \"remus100\"\nvehicle = \"vehicles/remus100.toml\"\ngains = \"gains/remus100.toml\"\nt_end = {}\ndt = 0.02\n[initial]\npose_deg = [0.0, 0.0, {depth}, 0.0, 0.0, {}]\n",
        (3.0 * length + 2.0 * spacing) / speed + 120.0,
        heading.to_degrees()
    );
    for (k, p) in corners.iter().enumerate() {
        let d = if k == 4 { depth + 4.0 * lcg(seed) } else { depth };
        let b = if k % 2 == 1 { "turn" } else { "line" };
        text += &format!(
            "[[segment]]\nbehavior = \"{b}\"\nto = [{}, {}]\ndepth = {}\nspeed = {speed}\n",
            p[0],
            p[1],
            d.max(2.0)
        );
    }
    text
}

/// Drawn surveys' runs: its verdict, its unreached waypoints and its failed checks.
fn fly_drawn(text: &str) -> (RunVerdict, usize, Vec<String>) {
    let scn = parse_scenario_with(text, "drawn.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    let r = cfbs::run_scenario(&scn, "drawn.toml", &[], None).unwrap();
    let failed = r
        .checks
        .iter()
        .filter(|c| c.fails())
        .map(|c| format!("{}: {}", c.name, c.summary))
        .collect();
    (r.verdict, r.mission.as_ref().unwrap().excursions.unreached.len(), failed)
}

/// Randomized missions: surveys of any direction, 100-250 m lines 70-120 m apart at 3-18 m
/// depth and 1.2-1.8 m/s, the last line changing depth, each pass every check in still
/// water.
#[test]
fn drawn_surveys_in_still_water_pass_every_check() {
    let mut seed = 5;
    for k in 0..8 {
        let text = drawn_survey(&mut seed);
        let (verdict, unreached, failed) = fly_drawn(&text);
        assert_eq!(verdict, RunVerdict::Passed, "survey {k}: {failed:?}\n{text}");
        assert_eq!(unreached, 0, "survey {k}");
    }
}

/// In a current up to 0.3 m/s from any direction each drawn survey is flown to its end and
/// every stability check holds; the verdict is never "passed" on a certified bound wider
/// than the tolerances.
#[test]
fn drawn_surveys_in_a_current_are_flown_and_judged_by_their_bounds() {
    let mut seed = 99;
    for k in 0..6 {
        let mut text = drawn_survey(&mut seed);
        let current = 0.1 + 0.1 * (1.0 + lcg(&mut seed));
        text += &format!("[current]\nspeed = {current}\ndirection_deg = {}\n", 180.0 * lcg(&mut seed));
        let (verdict, unreached, failed) = fly_drawn(&text);
        assert!(failed.is_empty(), "survey {k} ({current:.2} m/s): {failed:?}\n{text}");
        assert_eq!(unreached, 0, "survey {k}");
        assert!(
            matches!(verdict, RunVerdict::NotVerified | RunVerdict::Passed),
            "survey {k}: {verdict:?}"
        );
    }
}
