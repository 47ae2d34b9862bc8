//! The `V` of every behavior the trace records at each row (`ClosedLoop::lyapunov_all`,
//! which the AUV computes from one evaluation of the compensated errors) is each
//! behavior's `ClosedLoop::lyapunov` there, bit for bit: for the AUV (also in shifted
//! integral coordinates `e*` and under current, noise and model error), the BlueROV2 and
//! the second-order example. And the states the AUV says `V` does not read
//! (`ClosedLoop::lyapunov_ignores`) have a partial derivative of exactly 0 there.

use cfbs::load_scenario;
use cfbs::sim::trace::Trace;
use cfbs::sim::Mission;
use cfbs::system::{behavior, ClosedLoop};
use cfbs::vehicles::auv::closed_loop::AuvLoop;
use cfbs::vehicles::auv::scenario::AuvScenario;
use cfbs::vehicles::bluerov2::scenario::RovScenario;
use cfbs::vehicles::second_order::scenario::SecondOrderScenario;
use num_dual::Dual64;
use std::path::Path;

fn recorded_is_each<S: ClosedLoop>(m: &Mission<S>, trace: &Trace) {
    let nb = trace.behavior_names.len();
    assert!(nb >= 2);
    for k in 0..trace.len() {
        for b in 0..nb {
            let v = m.system.lyapunov(behavior::<S>(b), trace.state(k));
            assert_eq!(trace.v(k, b).to_bits(), v.to_bits(), "row {k}, behavior {b}");
        }
    }
}

/// The AUV missions of these tests: the pool triangle, the field triangle (current, noise,
/// model error) and a surface following.
fn auv_missions() -> Vec<(&'static str, Mission<AuvLoop>)> {
    [
        "scenarios/auv_triangle.toml",
        "scenarios/auv_triangle_field.toml",
        "scenarios/auv_surface.toml",
    ]
    .into_iter()
    .map(|file| {
        let scn = load_scenario(Path::new(file)).expect("the scenario reads");
        (file, scn.get::<AuvScenario>().expect("an AUV scenario").mission.clone())
    })
    .collect()
}

#[test]
fn the_recorded_v_of_every_behavior_is_its_lyapunov_function_bit_for_bit() {
    for (_, mut m) in auv_missions() {
        m.config.t_end = 30.0;
        let trace = m.simulate().expect("the run finishes");
        recorded_is_each(&m, &trace);
        m.system.e_star = [0.01, -0.02, 0.003, 0.0, -0.005];
        let trace = m.simulate().expect("the run finishes");
        recorded_is_each(&m, &trace);
    }
    let scn = load_scenario(Path::new("scenarios/bluerov2_survey.toml")).expect("the scenario reads");
    let mut m = scn.get::<RovScenario>().expect("a BlueROV2 scenario").mission.clone();
    m.config.t_end = 30.0;
    recorded_is_each(&m, &m.simulate().expect("the run finishes"));
    let scn = load_scenario(Path::new("scenarios/second_order_paper.toml")).expect("the scenario reads");
    let m = scn.get::<SecondOrderScenario>().expect("a second-order scenario").mission.clone();
    recorded_is_each(&m, &m.simulate().expect("the run finishes"));
}

/// `dV/dz_k = 0` exactly, by a dual number, for every state `k` each AUV behavior's `V` is
/// said to ignore, at rows of runs with shifted integral errors and under current, and at
/// random perturbations of them; and each state `V` reads has a nonzero partial somewhere.
#[test]
fn the_auv_states_v_ignores_have_a_zero_partial_derivative() {
    for (file, mut m) in auv_missions() {
        m.config.t_end = 20.0;
        m.system.e_star = [0.01, -0.02, 0.003, 0.0, -0.005];
        let trace = m.simulate().expect("the run finishes");
        let scale = m.system.perturbation_scale();
        let n = trace.state_names.len();
        for b in <cfbs::vehicles::auv::controller::AuvBehavior as cfbs::system::Behavior>::ALL {
            let ignored = m.system.lyapunov_ignores(*b);
            assert!(!ignored.is_empty());
            let mut read_somewhere = vec![false; n];
            for k in (0..trace.len()).step_by(97) {
                let perturbed = cfbs::checks::perturbed_state(trace.state(k), &scale, k);
                for z in [trace.state(k), &perturbed[..]] {
                    for (j, read) in read_somewhere.iter_mut().enumerate() {
                        let zd: Vec<Dual64> = (0..n).map(|i| Dual64::new(z[i], if i == j { 1.0 } else { 0.0 })).collect();
                        let d = m.system.lyapunov(*b, &zd).eps;
                        if ignored.contains(&j) {
                            assert_eq!(d, 0.0, "{file}: dV/d{} of {b:?} at row {k}", trace.state_names[j]);
                        } else if d != 0.0 {
                            *read = true;
                        }
                    }
                }
            }
            let read = (0..n).filter(|j| !ignored.contains(j)).collect::<Vec<_>>();
            let never: Vec<&String> = read
                .iter()
                .filter(|&&j| !read_somewhere[j])
                .map(|&j| &trace.state_names[j])
                .collect();
            assert!(never.is_empty(), "{file}: {b:?} reads {never:?} but never depends on them: say so");
        }
    }
}
