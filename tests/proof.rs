//! Proofs through the code ([`cfbs::proof`]): the derivative identity and the declared
//! structure, proved for every built-in behavior from its code, and refused for a loop
//! whose code differs from its declaration, without a mission run.

use cfbs::proof::{prove, CodeProof};
use cfbs::scenario::SECOND_ORDER_PAPER;
use cfbs::system::{ClosedLoop, Structured};
use cfbs::vehicles::second_order::closed_loop::SecondOrderBehavior;
use cfbs::{load_scenario, parse_scenario};
use std::path::Path;

fn show(p: &CodeProof) -> String {
    format!(
        "{}: identity {:?}, structure {:?}, degrees {} / {}, P(false) {:.1e}, {} sites, {} fresh",
        p.behavior,
        p.identity,
        p.structure,
        p.identity_degree,
        p.structure_degree,
        p.failure_probability,
        p.sites.len(),
        p.fresh
    )
}

#[test]
fn second_order_behaviors_are_proved_from_their_code() {
    let scn = parse_scenario(SECOND_ORDER_PAPER, "paper").expect("the scenario reads");
    let s = scn.get::<cfbs::vehicles::second_order::scenario::SecondOrderScenario>().unwrap();
    let sys = s.mission.system.nominal();
    let z = [0.3, -0.2, 0.1, 0.25, 0.05, -0.1, 0.02, 0.01];
    for (b, seg) in [(SecondOrderBehavior::B1, 0), (SecondOrderBehavior::B2, 1)] {
        let p = prove(&sys, &s.mission.planner.segments[seg].mode, 1.0, &z, 7);
        eprintln!("{}", show(&p));
        assert!(
            p.identity.proved() && p.structure.as_ref().is_some_and(|s| s.proved()),
            "{b:?}: {}",
            show(&p)
        );
    }
}

#[test]
fn auv_behaviors_are_proved_from_their_code() {
    for (file, seg) in [
        ("scenarios/auv_triangle.toml", 1),
        ("scenarios/auv_triangle.toml", 0),
        ("scenarios/auv_surface.toml", 1),
    ] {
        let scn = load_scenario(Path::new(file)).expect("the scenario reads");
        let s = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().unwrap();
        let sys = s.mission.system.nominal();
        let mode = &s.mission.planner.segments[seg].mode;
        let mut z = s.mission.initial.clone();
        sys.reset(mode, 3.0, &mut z);
        let scale = sys.perturbation_scale();
        let z = cfbs::checks::perturbed_state(&z, &scale.iter().map(|s| 0.01 * s).collect::<Vec<_>>(), 3);
        let t0 = std::time::Instant::now();
        let p = prove(&sys, mode, 3.0, &z, 11);
        eprintln!("{file} {}: {:?}", show(&p), t0.elapsed());
        assert!(
            p.identity.proved() && p.structure.as_ref().is_some_and(|s| s.proved()),
            "{file}: {}",
            show(&p)
        );
    }
}

/// Each planted control-law fault a vehicle takes is refused by the proof alone: the
/// identity (and, where the law no longer has the declared structure, the structure),
/// without a mission run.
#[test]
fn planted_control_law_faults_are_refused_by_the_proof() {
    use cfbs::fault::Fault;
    let scn = parse_scenario(SECOND_ORDER_PAPER, "paper").expect("the scenario reads");
    let s = scn.get::<cfbs::vehicles::second_order::scenario::SecondOrderScenario>().unwrap();
    let z = [0.3, -0.2, 0.1, 0.25, 0.05, -0.1, 0.02, 0.01];
    for (fault, seg) in [(Fault::DropBackstepping, 0), (Fault::DropIntegral, 0), (Fault::DropIntegral, 1)] {
        let m = s.with_faults(&[fault]).unwrap();
        let p = prove(&m.system.nominal(), &m.planner.segments[seg].mode, 1.0, &z, 7);
        eprintln!("{fault:?}: {}", show(&p));
        assert!(!p.identity.proved(), "{fault:?}: {}", show(&p));
    }
    for (file, seg, fault) in [
        ("scenarios/auv_triangle.toml", 1, Fault::FlipRollSign),
        ("scenarios/auv_triangle.toml", 1, Fault::DropIntegral),
        ("scenarios/auv_triangle.toml", 0, Fault::DropIntegral),
        ("scenarios/auv_surface.toml", 1, Fault::FlipRollSign),
    ] {
        let scn = load_scenario(Path::new(file)).expect("the scenario reads");
        let s = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().unwrap();
        let m = s.with_faults(&[fault]).unwrap();
        let sys = m.system.nominal();
        let mode = &m.planner.segments[seg].mode;
        let mut z = m.initial.clone();
        sys.reset(mode, 3.0, &mut z);
        let scale: Vec<f64> = sys.perturbation_scale().iter().map(|s| 0.01 * s).collect();
        let z = cfbs::checks::perturbed_state(&z, &scale, 3);
        let p = prove(&sys, mode, 3.0, &z, 11);
        eprintln!("{file} {fault:?}: {}", show(&p));
        assert!(!p.identity.proved(), "{file} {fault:?}: {}", show(&p));
    }
}
