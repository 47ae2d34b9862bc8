//! Randomized AUV missions (proptest): waypoints in the pool, speeds 0.1-1 m/s, depths
//! 1-8 m, attitude commands within +-60 deg, random holds, gains around the paper's, random
//! initial states. Under a perfect model no check fails (states where a thruster saturates
//! are outside the theorem and reported so); with small currents the run completes, the
//! nominal Lyapunov checks are labeled outside the assumptions, and the robust (ISS) checks
//! judge the run and never fail. Nothing panics, no NaN appears.

use cfbs::checks::Status;
use cfbs::parse_scenario_with;
use cfbs::run_scenario;
use cfbs::scenario::Files;
use proptest::prelude::*;
use std::path::Path;

#[derive(Clone, Debug)]
enum Leg {
    B1 { to: [f64; 3], speed: f64, roll: f64, pitch: f64 },
    B2 { depth: f64, att: [f64; 3], hold: f64 },
}

fn leg() -> impl Strategy<Value = Leg> {
    prop_oneof![
        (
            (-30.0f64..30.0, -20.0f64..20.0, 1.0f64..8.0),
            0.1f64..1.0,
            -60.0f64..60.0,
            -60.0f64..60.0
        )
            .prop_map(|((n, e, d), speed, roll, pitch)| Leg::B1 {
                to: [n, e, d],
                speed,
                roll,
                pitch
            }),
        (1.0f64..8.0, -60.0f64..60.0, -60.0f64..60.0, -180.0f64..180.0, 5.0f64..25.0).prop_map(|(depth, r, p, y, hold)| Leg::B2 {
            depth,
            att: [r, p, y],
            hold
        }),
    ]
}

fn mission_text(legs: &[Leg], start: [f64; 4], current: Option<[f64; 2]>) -> String {
    let mut s = format!(
        "example = \"auv\"\nvehicle = \"vehicles/cetus2.toml\"\ngains = \"random-gains.toml\"\nt_end = 150.0\ndt = 0.01\n\
         [initial]\nposition = [{}, {}, {}]\nattitude_deg = [0.0, 0.0, {}]\nintegral_errors = [0.01, 0.01, 0.002, 0.002, 0.002]\n\
         [planner]\nmin_dwell = 2.0\nhysteresis = 0.2\n",
        start[0], start[1], start[2], start[3]
    );
    if let Some([cn, ce]) = current {
        s += &format!("[environment]\ncurrent = {{ constant = [{cn}, {ce}, 0.0], tau = 30.0, sigma = 0.01, seed = 7 }}\n");
    }
    for l in legs {
        match l {
            Leg::B1 { to, speed, roll, pitch } => {
                s += &format!(
                    "[[segment]]\nbehavior = \"B1\"\nto = [{}, {}, {}]\nspeed = {speed}\nattitude_deg = [{roll}, {pitch}]\n",
                    to[0], to[1], to[2]
                )
            }
            Leg::B2 { depth, att, hold } => {
                s += &format!(
                    "[[segment]]\nbehavior = \"B2\"\nduration = {hold}\ndepth = {depth}\nattitude_deg = [{}, {}, {}]\n",
                    att[0], att[1], att[2]
                )
            }
        }
    }
    s
}

fn gains_text(scale: f64) -> String {
    std::fs::read_to_string("scenarios/gains/paper.toml")
        .unwrap()
        .replace("k_ne = 0.2", &format!("k_ne = {}", 0.2 * scale))
        .replace("k_vel = [4.8, 4.8]", &format!("k_vel = [{0}, {0}]", 4.8 * scale))
        .replace(
            "k_rate = [4.8, 5.0, 4.0]",
            &format!("k_rate = [{}, {}, {}]", 4.8 * scale, 5.0 * scale, 4.0 * scale),
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20, ..ProptestConfig::default() })]

    #[test]
    fn random_missions_never_fail_a_check_and_never_panic(
        legs in prop::collection::vec(leg(), 1..5),
        scale in 0.8f64..1.2,
        start in (-10.0f64..10.0, -10.0f64..10.0, 1.0f64..6.0, -180.0f64..180.0),
        current in prop::option::of((-0.05f64..0.05, -0.05f64..0.05)),
    ) {
        let dir = std::env::temp_dir().join(format!("cfbs-random-auv-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("vehicles")).unwrap();
        std::fs::copy("scenarios/vehicles/cetus2.toml", dir.join("vehicles/cetus2.toml")).unwrap();
        std::fs::write(dir.join("random-gains.toml"), gains_text(scale)).unwrap();
        let text = mission_text(&legs, [start.0, start.1, start.2, start.3], current.map(|c| [c.0, c.1]));
        let scn = parse_scenario_with(&text, "random.toml", Files::Folder(Path::new(&dir))).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let r = run_scenario(&scn, "random.toml", &[], None).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for c in &r.checks {
            // what happened to the vehicle may fail (a random mission may tumble it past the
            // certified envelope: tests/outcome.rs holds that rule); no stability claim may
            if c.name == "mission_outcome" {
                prop_assert!(c.status != Status::Failed || c.summary.starts_with("the mission failed: "), "{}", c.summary);
                continue;
            }
            prop_assert!(c.status != Status::Failed, "{} [{:?}]: {}", c.name, c.behavior, c.summary);
            let nominal = c.name == "lyapunov_trace" || c.name == "switching_nonincreasing";
            if current.is_some() && nominal {
                // under a current the nominal checks do not apply; the robust ones judge
                prop_assert_eq!(c.status, Status::OutsideAssumptions);
            }
        }
        if current.is_some() {
            prop_assert!(r.checks.iter().any(|c| c.name == "iss_trace"), "no robust check");
        }
    }
}
