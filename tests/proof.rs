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

/// A proof point of mission `m`'s segment `seg`: the initial state with the segment's reset
/// applied, moved by a hundredth of the loop's perturbation scale (off the zero-error states,
/// where a series branch is taken).
fn proof_point<S: ClosedLoop>(sys: &S, m: &cfbs::sim::Mission<S>, seg: usize, t: f64) -> Vec<f64> {
    let mut z = m.initial.clone();
    sys.reset(&m.planner.segments[seg].mode, t, &mut z);
    let scale: Vec<f64> = sys.perturbation_scale().iter().map(|s| 0.01 * s).collect();
    cfbs::checks::perturbed_state(&z, &scale, 3)
}

#[test]
fn bluerov2_behaviors_are_proved_from_their_code_and_its_faults_refused() {
    use cfbs::fault::Fault;
    let scn = load_scenario(Path::new("scenarios/bluerov2_survey.toml")).expect("the scenario reads");
    let s = scn.get::<cfbs::vehicles::bluerov2::scenario::RovScenario>().unwrap();
    for faults in [&[][..], &[Fault::DropBackstepping], &[Fault::DropIntegral], &[Fault::FlipRollSign]] {
        let m = s.with_faults(faults).unwrap();
        let sys = m.system.nominal();
        for seg in [0, 1] {
            let z = proof_point(&sys, &m, seg, 2.0);
            let p = prove(&sys, &m.planner.segments[seg].mode, 2.0, &z, 5);
            eprintln!("{faults:?} {}", show(&p));
            let proved = p.identity.proved() && p.structure.as_ref().is_some_and(|s| s.proved());
            assert_eq!(proved, faults.is_empty(), "{faults:?}: {}", show(&p));
        }
    }
}

#[test]
fn the_yaw_loops_identity_is_proved_from_their_code() {
    use cfbs::fault::Fault;
    let scn = load_scenario(Path::new("scenarios/yaw_wn_sweep.toml")).expect("the scenario reads");
    let study = scn.get::<cfbs::vehicles::yaw::scenario::YawScenario>().unwrap();
    for (faults, holds) in [(&[][..], true), (&[Fault::DropBackstepping][..], false)] {
        let study = study.with_faults(faults).unwrap();
        for m in [&study.backstepping, &study.cfbs[0].1] {
            let z = proof_point(&m.system, m, 0, 0.5);
            let p = cfbs::proof::prove_identity(&m.system, &m.planner.segments[0].mode, 0.5, &z, 9);
            eprintln!("yaw {:?} {faults:?}: {}", m.system.variant, show(&p));
            assert_eq!(p.identity.proved(), holds, "{:?} {faults:?}: {}", m.system.variant, show(&p));
            assert!(holds || matches!(p.identity, cfbs::proof::Outcome::Refuted(_)), "{}", show(&p));
        }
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

/// A user's surge loop, written through the public traits only: speed `u` of a vehicle of
/// mass `m` with quadratic drag, one behavior tracking a filtered speed command with
/// integral action, and a `structure()` that declares the gain `k_declared` where the
/// controller flies `k`.
mod surge {
    use cfbs::filter::{CommandFilter, FilterLimits};
    use cfbs::kernel::rational::from_f64;
    use cfbs::kernel::structure::ErrorStructure;
    use cfbs::planner::{Planner, Segment, SegmentEnd, Supervision};
    use cfbs::real::Real;
    use cfbs::sim::{Mission, SimConfig};
    use cfbs::system::{Behavior, ClosedLoop, Structured};
    use num_traits::Zero;

    #[derive(Clone, Debug)]
    pub struct Surge {
        pub m: f64,
        pub drag: f64,
        pub k: f64,
        pub k_declared: f64,
        pub ki: f64,
        pub filter: CommandFilter,
    }

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub struct Speed;

    impl Behavior for Speed {
        const ALL: &'static [Self] = &[Speed];
        fn name(self) -> &'static str {
            "speed"
        }
        fn index(self) -> usize {
            0
        }
    }

    // state: [u, u_c, u_c', e]
    impl ClosedLoop for Surge {
        type Mode = f64;
        type Behavior = Speed;
        fn state_names(&self) -> Vec<String> {
            ["u", "u_c", "u_c_dot", "e"].map(String::from).to_vec()
        }
        fn behavior_of(&self, _: &f64) -> Speed {
            Speed
        }
        fn field<T: Real>(&self, target: &f64, _t: f64, z: &[T], dz: &mut [T]) {
            let (u, uc, uc_d, e) = (z[0], z[1], z[2], z[3]);
            let nu = u - uc;
            let drag = T::c(self.drag) * u * u.abs();
            let tau = T::c(self.m) * (-T::c(self.k) * nu - T::c(self.ki) * e + uc_d) + drag;
            dz[0] = (tau - drag) / T::c(self.m);
            (dz[1], dz[2]) = self.filter.derivative(uc, uc_d, T::c(*target));
            dz[3] = nu;
        }
        fn reset(&self, _: &f64, _t: f64, z: &mut [f64]) {
            (z[1], z[2]) = self.filter.reset_state(z[0], 0.0);
        }
        fn lyapunov<T: Real>(&self, _: Speed, z: &[T]) -> T {
            let nu = z[0] - z[1];
            T::c(0.5) * nu * nu + T::c(0.5 * self.ki) * z[3] * z[3]
        }
        fn decrease<T: Real>(&self, _: Speed, z: &[T]) -> T {
            let nu = z[0] - z[1];
            T::c(self.k) * nu * nu
        }
        fn outputs(&self, _: &f64, _t: f64, _z: &[f64]) -> Vec<f64> {
            Vec::new()
        }
        fn output_names(&self) -> Vec<String> {
            Vec::new()
        }
    }

    impl Structured for Surge {
        fn structure(&self, _: Speed) -> ErrorStructure {
            let q = from_f64;
            let zero = || cfbs::kernel::rational::Q::zero();
            ErrorStructure {
                names: vec!["nu".into(), "e".into()],
                p: vec![q(1.0), q(self.ki)],
                k: vec![q(self.k_declared), zero()],
                constant: vec![vec![zero(), -q(self.ki)], vec![q(1.0), zero()]],
                sigma: Vec::new(),
            }
        }
        fn errors<T: Real>(&self, _: Speed, z: &[T]) -> Vec<T> {
            vec![z[0] - z[1], z[3]]
        }
        fn sigma<T: Real>(&self, _: Speed, _z: &[T]) -> Vec<T> {
            Vec::new()
        }
        fn nominal(&self) -> Self {
            self.clone()
        }
    }

    pub fn mission(k_declared: f64) -> Mission<Surge> {
        let filter = CommandFilter::new(20.0, 1.0, FilterLimits::NONE).unwrap();
        let system = Surge {
            m: 30.48,
            drag: 13.5,
            k: 2.0,
            k_declared,
            ki: 0.3,
            filter,
        };
        Mission {
            system,
            planner: Planner {
                segments: vec![Segment {
                    mode: 1.0,
                    end: SegmentEnd::Duration(20.0),
                }],
                min_dwell: 1.0,
                hysteresis: 0.0,
                reset_on_switch: true,
                supervision: Supervision::Sequence,
            },
            initial: vec![0.2, 0.0, 0.0, 0.0],
            config: SimConfig {
                dt: 0.01,
                t_end: 20.0,
                max_switches: 10,
            },
            required_dwell: 1.0,
            zeno_window: 10.0,
        }
    }
}

/// The user's surge loop that declares `K = 8` and flies `K = 2`: its run's
/// `structure_proof` fails naming the entry and both values (the identity, which its `W`
/// states with the flown gain, is proved); declared right, both are proved.
#[test]
fn a_users_declaration_that_differs_from_its_code_is_refused() {
    use cfbs::checks::{check_mission, robust, CheckId, Status};
    for (declared, holds) in [(8.0, false), (2.0, true)] {
        let m = surge::mission(declared);
        let trace = m.simulate().unwrap();
        let mut r = check_mission(&m, &trace);
        r.extend(robust::check(&m, &trace, &cfbs::certify::robust_certificates(&m.system)));
        let get = |id: CheckId| r.iter().find(|c| c.name == id).unwrap_or_else(|| panic!("{id}: {r:#?}"));
        assert_eq!(
            get(CheckId::IdentityProof).status,
            Status::Passed,
            "{}",
            get(CheckId::IdentityProof).summary
        );
        let s = get(CheckId::StructureProof);
        if holds {
            assert_eq!(s.status, Status::Passed, "{}", s.summary);
        } else {
            assert_eq!(s.status, Status::Failed, "{}", s.summary);
            assert!(
                s.summary.contains("entry (nu, nu)")
                    && s.summary.contains("declared -8.000000")
                    && s.summary.contains("the code's -2.000000"),
                "{}",
                s.summary
            );
        }
    }
}

/// `cfbs certify` holds a proved code-structure and code-identity claim for every built-in
/// behavior of the gains files; the kernel refuses values that break an identity and
/// evidence that cannot decide; `cfbs check` runs the code again and refuses a certificate
/// whose code claims are missing or whose values are not the code's.
#[test]
fn certificates_hold_the_proofs_through_the_code_and_check_them() {
    use cfbs::kernel::verify::Verdict;
    let registry = cfbs::Registry::builtin();
    for (file, behaviors) in [
        (
            "scenarios/gains/paper.toml",
            &["auv/B1", "auv/B2", "auv/B3", "second_order/B1", "second_order/B2"][..],
        ),
        ("scenarios/gains/bluerov2.toml", &["bluerov2/station", "bluerov2/track"][..]),
    ] {
        let t0 = std::time::Instant::now();
        let cert = registry.certify_file(Path::new(file)).unwrap();
        let made = t0.elapsed();
        for b in behaviors {
            for kind in ["code-structure", "code-identity"] {
                let c = cert.claim(&format!("{b}/{kind}")).unwrap_or_else(|| panic!("{b}/{kind} missing"));
                assert_eq!(c.verdict, Verdict::Proved, "{b}/{kind}: {}", c.detail);
                assert!(c.detail.contains("modulo p ="), "{}", c.detail);
            }
        }
        let t0 = std::time::Instant::now();
        let report = registry.check(&cert, None);
        eprintln!("{file}: certified in {made:?}, checked in {:?}", t0.elapsed());
        assert!(report.passed(), "{:?}", report.problems);

        let tampered = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut v = serde_json::to_value(&cert).unwrap();
            edit(&mut v);
            let c: cfbs::certify::Certificate = serde_json::from_value(v).unwrap();
            registry.check(&c, None)
        };
        let at =
            |v: &mut serde_json::Value, id: &str| -> usize { v["claims"].as_array().unwrap().iter().position(|c| c["id"] == id).unwrap() };
        let id = format!("{}/code-identity", behaviors[0]);
        // a value off by one: the kernel refutes the claim
        let r = tampered(&|v| {
            let k = at(v, &id);
            let w: u64 = v["claims"][k]["evidence"]["points"][0]["w"].as_str().unwrap().parse().unwrap();
            v["claims"][k]["evidence"]["points"][0]["w"] = serde_json::Value::String((w ^ 1).to_string());
        });
        assert!(!r.passed() && r.problems.iter().any(|p| p.at == id), "{:?}", r.problems);
        // self-consistent zeros: the kernel cannot decide on them
        let r = tampered(&|v| {
            let k = at(v, &id);
            for p in v["claims"][k]["evidence"]["points"].as_array_mut().unwrap() {
                for key in ["nu", "nu_dot", "sigma"] {
                    for x in p[key].as_array_mut().unwrap() {
                        *x = "0".into();
                    }
                }
                for key in ["v", "v_dot", "w"] {
                    p[key] = "0".into();
                }
            }
        });
        assert!(!r.passed(), "{:?}", r.problems);
        // a code claim left out: the kernel has nothing to check, cfbs check runs the code
        let r = tampered(&|v| {
            let k = at(v, &id);
            v["claims"].as_array_mut().unwrap().remove(k);
        });
        assert!(
            r.problems.iter().any(|p| p.at == id && p.reason.starts_with("missing")),
            "{:?}",
            r.problems
        );
        assert!(cfbs::certify::check_with(
            &serde_json::from_value({
                let mut v = serde_json::to_value(&cert).unwrap();
                let k = at(&mut v, &id);
                v["claims"].as_array_mut().unwrap().remove(k);
                v
            })
            .unwrap(),
            None,
            &registry.derivations()
        )
        .passed());
    }
}

/// A loop that declares nothing can have its structure derived from its code: the user's
/// surge loop gives `K = diag(2, 0)`, `S_0 = [[0, -Ki], [1, 0]]`, `P = diag(1, Ki)` exactly,
/// and the second-order example's B1 gives what its derivation declares.
#[test]
fn a_structure_is_derived_from_the_code() {
    use cfbs::kernel::rational::parse;
    let q = |s: &str| parse(s).unwrap();
    let m = surge::mission(99.0);
    let mut z = m.initial.clone();
    m.system.reset(&m.planner.segments[0].mode, 0.0, &mut z);
    let z = cfbs::checks::perturbed_state(&z, &[0.1; 4], 1);
    let st = cfbs::proof::derive_structure(&m.system, &m.planner.segments[0].mode, 0.0, &z, &["nu", "e"]).unwrap();
    assert_eq!(st.k, vec![q("2"), q("0")]);
    assert_eq!(st.constant, vec![vec![q("0"), q("-3/10")], vec![q("1"), q("0")]]);
    assert_eq!(st.p, vec![q("1"), q("3/10")]);
    assert!(cfbs::kernel::verify::structure_holds(&st).is_ok());

    let scn = parse_scenario(SECOND_ORDER_PAPER, "paper").expect("the scenario reads");
    let s = scn.get::<cfbs::vehicles::second_order::scenario::SecondOrderScenario>().unwrap();
    let sys = s.mission.system.nominal();
    let z = [0.3, -0.2, 0.1, 0.25, 0.05, -0.1, 0.02, 0.01];
    let mode = &s.mission.planner.segments[0].mode;
    let st = cfbs::proof::derive_structure(&sys, mode, 1.0, &z, &["nu1", "nu2", "e"]).unwrap();
    assert_eq!(st, sys.structure(SecondOrderBehavior::B1));
    // the wrong number of names, and a loop whose matrix depends on the state, are refused
    assert!(cfbs::proof::derive_structure(&sys, mode, 1.0, &z, &["nu1"]).is_err());
    let scn = load_scenario(Path::new("scenarios/auv_triangle.toml")).unwrap();
    let a = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().unwrap();
    let auv = a.mission.system.nominal();
    let z = proof_point(&auv, &a.mission, 1, 3.0);
    let names: Vec<String> = auv.structure(cfbs::vehicles::auv::controller::AuvBehavior::B1).names;
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let e = cfbs::proof::derive_structure(&auv, &a.mission.planner.segments[1].mode, 3.0, &z, &names).unwrap_err();
    assert!(e.contains("depends on the state"), "{e}");
}
