//! Theorem 3 for B1, B2 and B3: the exact derivative of each V_i along the implemented AUV
//! closed loop equals -W_i within 1e-9 relative at random states of the behavior's valid
//! domain (perfect model, no saturation); and the faults that break it are caught.

use cfbs::checks::lyapunov_derivative::{derivative_at, sample_holds};
use cfbs::load_scenario;
use cfbs::planner::leg::Leg;
use cfbs::planner::signal::Signal;
use cfbs::vehicles::auv::closed_loop::{AuvLoop, AuvMode, Following, Sensing, DIM};
use cfbs::vehicles::auv::surface::{Bowl, Surface};
use proptest::prelude::*;
use std::path::Path;

fn vehicle() -> AuvLoop {
    let scn_s = load_scenario(Path::new("scenarios/auv_triangle.toml")).expect("the scenario reads");
    let Some(s) = scn_s.get::<cfbs::vehicles::auv::scenario::AuvScenario>() else {
        panic!("triangle")
    };
    let mut sys = s.mission.system.clone();
    sys.plant.thrust_limit_pct = f64::INFINITY; // the theorem assumes no saturation
    sys
}

fn pool() -> Surface {
    Surface::Bowl(Bowl {
        centre: [0.0, 0.0],
        half_length: 45.72,
        half_width: 30.48,
        centre_depth: 11.58,
        rim_depth: 4.88,
    })
}

/// A state in the behaviors' valid domain: |roll|, |pitch| < 60 deg.
fn state() -> impl Strategy<Value = Vec<f64>> {
    (
        prop::collection::vec(-1.0f64..1.0, DIM),
        (-1.05f64..1.05, -1.05f64..1.05, -3.2f64..3.2),
        (-20.0f64..20.0, -20.0f64..20.0, 1.0f64..8.0),
        0.0f64..100.0,
    )
        .prop_map(|(u, att, pos, clock)| {
            let mut z = u;
            z[0] = pos.0;
            z[1] = pos.1;
            z[2] = pos.2;
            z[3] = att.0;
            z[4] = att.1;
            z[5] = att.2;
            for k in 0..11 {
                z[12 + 2 * k] = z[k.min(11)] + 0.3 * z[12 + 2 * k]; // filtered commands near the states
            }
            z[16] = z[2] + 0.5 * z[17];
            z[45] = clock;
            z[46..49].iter_mut().for_each(|c| *c = 0.0);
            z
        })
}

fn modes() -> impl Strategy<Value = AuvMode> {
    prop_oneof![
        (prop::array::uniform3(-20.0f64..20.0), 0.1f64..1.0, -1.0f64..1.0, -1.0f64..1.0).prop_map(|(to, speed, phi, theta)| AuvMode::B1 {
            leg: Leg {
                from: [0.0, 0.0, 2.0],
                to: [to[0], to[1], 1.0 + to[2].abs() / 3.0],
                speed,
            },
            attitude: [phi, theta],
            reverse: false,
        }),
        (1.0f64..8.0, -1.0f64..1.0, -1.0f64..1.0, -3.0f64..3.0, 0.0f64..1.0).prop_map(|(d, phi, theta, psi, u)| AuvMode::B2 {
            depth: Signal::Constant { value: d },
            attitude: [
                Signal::Constant { value: phi },
                Signal::Constant { value: theta },
                Signal::Sine {
                    amplitude: psi,
                    omega: 0.1,
                    phase: 0.0,
                    offset: 0.0
                }
            ],
            speed: Signal::Constant { value: u },
        }),
        (prop::array::uniform2(-20.0f64..20.0), 0.1f64..1.0, 1.0f64..3.0).prop_map(|(to, speed, standoff)| AuvMode::B3 {
            leg: Leg {
                from: [0.0, 0.0],
                to,
                speed,
            },
            follow: Following {
                surface: pool(),
                standoff,
                sensing: Sensing::Map,
            },
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn v_dot_equals_minus_w_in_every_behavior(z in state(), mode in modes(), t in 0.0f64..500.0) {
        let sys = vehicle();
        let s = derivative_at(&sys, &mode, t, &z);
        prop_assert!(sample_holds(&s), "{mode:?}: residual {:e}, V' = {:e}, -W = {:e}", s.residual, s.vdot, -s.w);
        prop_assert!(s.vdot <= 1e-9 * s.scale.max(s.w));
    }
}

/// Mutants: the printed (3.12) roll sign in the allocation, and the backstepping terms left
/// out, each break the identity at most random states.
#[test]
fn flipped_roll_sign_and_dropped_backstepping_break_it() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    for fault in ["flip-roll-sign", "drop-backstepping"] {
        let mut sys = vehicle();
        match fault {
            "flip-roll-sign" => sys.controller.flip_roll_sign = true,
            _ => sys.controller.drop_backstepping = true,
        }
        let mut caught = 0;
        for _ in 0..100 {
            let z = state().new_tree(&mut runner).unwrap().current();
            let mode = modes().new_tree(&mut runner).unwrap().current();
            if !sample_holds(&derivative_at(&sys, &mode, 10.0, &z)) {
                caught += 1;
            }
        }
        assert!(caught > 90, "{fault}: only {caught} of 100 random states caught");
    }
}

/// The allocation the controller inverts is the matrix the plant applies (with the roll
/// sign of (3.15)), and allocating a wrench then applying it gives that wrench back.
#[test]
fn allocation_and_plant_use_one_matrix() {
    let sys = vehicle();
    let plant_l = sys.plant.params.allocation();
    assert_eq!(sys.controller.allocation(), plant_l);
    assert_eq!(plant_l[(2, 1)], sys.plant.params.lry, "tau_p = Lry (T1 - T3), as (3.15)");
    let wrench = nalgebra::Vector5::new(10.0, -5.0, 1.0, -2.0, 3.0);
    let back = plant_l * sys.controller.allocate(&wrench);
    assert!((back - wrench).amax() < 1e-12);
    let mut flipped = sys.clone();
    flipped.controller.flip_roll_sign = true;
    assert_ne!(flipped.controller.allocation(), plant_l);
    let back = flipped.controller.allocation() * flipped.controller.allocate(&wrench);
    assert!((back - wrench).amax() < 1e-12, "the fault's allocation inverts its own matrix");
}

/// The AUV errata (proofs/ERRATA.md, A1-A5): each printed form, switched on
/// alone, breaks `V' = -W` at most random states of the behavior it belongs to; the
/// corrected forms (the default, tested above) hold.
#[test]
fn each_printed_form_breaks_the_identity() {
    use cfbs::vehicles::auv::controller::PrintedForms;
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let b1 = |z: &[f64]| AuvMode::B1 {
        leg: Leg {
            from: [0.0, 0.0, 2.0],
            to: [z[0] + 10.0, z[1] - 5.0, 3.0],
            speed: 0.5,
        },
        attitude: [0.3, -0.2],
        reverse: false,
    };
    let b2 = |_: &[f64]| AuvMode::B2 {
        depth: Signal::Constant { value: 3.0 },
        attitude: [
            Signal::Constant { value: 0.2 },
            Signal::Constant { value: -0.3 },
            Signal::Constant { value: 1.0 },
        ],
        speed: Signal::Constant { value: 0.3 },
    };
    type ModeFn = fn(&[f64]) -> AuvMode;
    let cases: [(&str, PrintedForms, ModeFn); 5] = [
        (
            "(4.5)-(4.6) F = M(F_n - ...)",
            PrintedForms {
                force_law: true,
                ..Default::default()
            },
            b1,
        ),
        (
            "(4.5)-(4.6) F = M(F_n - ...) in B2",
            PrintedForms {
                force_law: true,
                ..Default::default()
            },
            b2,
        ),
        (
            "(4.62) w_bs = Omega^T nu / p2w",
            PrintedForms {
                w_backstep: true,
                ..Default::default()
            },
            b1,
        ),
        (
            "(4.67) xi_d' with w - w_c_o",
            PrintedForms {
                xi_d: true,
                ..Default::default()
            },
            b2,
        ),
        (
            "T_nc with commanded angles",
            PrintedForms {
                t_nc_commanded: true,
                ..Default::default()
            },
            b1,
        ),
    ];
    for (name, printed, mode) in cases {
        let mut sys = vehicle();
        sys.controller.printed = printed;
        let mut caught = 0;
        for _ in 0..100 {
            let z = state().new_tree(&mut runner).unwrap().current();
            if !sample_holds(&derivative_at(&sys, &mode(&z), 10.0, &z)) {
                caught += 1;
            }
        }
        assert!(caught > 90, "{name}: only {caught} of 100 random states broke the identity");
    }
}
