//! The AUV's field is the controller's applied thrust through the plant, whatever the
//! controller reads. The field hands the plant's attitude trigonometry to the controller
//! when the loop reads the truth (and the controller's drift is the plant's only where its
//! model is the plant's: a field that shared it would be wrong under a model error); here
//! it is checked against the two computed apart, in `f64` and along random directions in
//! dual numbers, on a loop that reads the truth, one under measurement noise and one that
//! reads the navigation estimate (whose attitude error is sometimes exactly 0 while its
//! derivative is not: a dual number's `==` sees only the value, so the sharing must not be
//! decided by comparing values), each with and without a model error (a plant whose drag
//! and buoyancy are not the controller's model's).

use cfbs::load_scenario;
use cfbs::navigation::columns as nav;
use cfbs::real::Real;
use cfbs::system::ClosedLoop;
use cfbs::vehicles::auv::attitude::Rotation;
use cfbs::vehicles::auv::closed_loop::{AuvLoop, AuvMode, DIM};
use cfbs::vehicles::auv::plant::AuvState;
use num_dual::Dual64;
use proptest::prelude::*;
use std::path::Path;

const FILES: [&str; 3] = [
    "scenarios/auv_triangle.toml",
    "scenarios/auv_triangle_field.toml",
    "scenarios/auv_triangle_nav.toml",
];

fn mission(file: &str) -> (AuvLoop, AuvMode, Vec<f64>) {
    let scn = load_scenario(Path::new(file)).expect("the scenario reads");
    let s = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().expect("an AUV scenario");
    let m = &s.mission;
    (m.system.clone(), m.planner.segments[0].mode.clone(), m.initial.clone())
}

/// The attitude and body-velocity rows of the field (those the current does not enter),
/// computed apart: the controller's applied thrust (its own reading and trigonometry) through
/// the plant at the true state.
fn apart<T: Real>(sys: &AuvLoop, mode: &AuvMode, t: f64, z: &[T]) -> Vec<T> {
    let (_, _, applied) = sys.control(mode, t, z);
    let x = AuvState::from_slice(z);
    let mut out = vec![T::zero(); 12];
    sys.plant.derivative(&x, &Rotation::new(x.att), &applied, [T::zero(); 3], &mut out);
    out[3..].to_vec()
}

fn field<T: Real>(sys: &AuvLoop, mode: &AuvMode, t: f64, z: &[T]) -> Vec<T> {
    let mut dz = vec![T::zero(); z.len()];
    sys.field(mode, t, z, &mut dz);
    dz[3..12].to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn the_field_is_the_applied_thrust_through_the_plant(
        which in 0usize..3,
        att in prop::array::uniform3(-0.9f64..0.9),
        vel in prop::array::uniform3(-0.5f64..0.5),
        nav_error in prop::array::uniform12(-0.05f64..0.05),
        zero_attitude_error in any::<bool>(),
        model_error in prop::option::of(0.5f64..1.5),
        direction in prop::collection::vec(-1.0f64..1.0, 256),
        t in 0.0f64..100.0,
    ) {
        let (mut sys, mode, z0) = mission(FILES[which]);
        if let Some(factor) = model_error {
            sys.plant.params = sys.plant.params.drag_scaled(factor);
        }
        let mut z = z0.clone();
        z[3..6].copy_from_slice(&att);
        z[6..9].copy_from_slice(&vel);
        if z.len() > DIM {
            z[DIM + nav::ERR..DIM + nav::ERR + 12].copy_from_slice(&nav_error);
            if zero_attitude_error {
                z[DIM + nav::ERR + 3..DIM + nav::ERR + 6].iter_mut().for_each(|e| *e = 0.0);
            }
        }
        prop_assert_eq!(field(&sys, &mode, t, &z), apart(&sys, &mode, t, &z));
        let zd: Vec<Dual64> = z.iter().zip(direction.iter().cycle()).map(|(&x, &v)| Dual64::new(x, v)).collect();
        let (shared, separate) = (field(&sys, &mode, t, &zd), apart(&sys, &mode, t, &zd));
        for (a, b) in shared.iter().zip(&separate) {
            prop_assert_eq!((a.re, a.eps), (b.re, b.eps), "{}", FILES[which]);
        }
    }
}

/// The current's driving noise drawn up front is `gaussian`'s, inside the drawn periods and
/// past them (where it is drawn when asked), and a loop's equality does not depend on it.
#[test]
fn the_drawn_driving_noise_is_the_seeded_one() {
    use cfbs::vehicles::auv::closed_loop::Current;
    let bare = Current {
        constant: [0.01, 0.0, 0.0],
        tau: Some(30.0),
        sigma: 0.01,
        period: 0.1,
        seed: 77,
        drawn: Default::default(),
    };
    let drawn = bare.clone().drawn_to(1.0);
    assert_eq!(format!("{:?}", drawn.drawn), "DrawnNoise(10 periods of seed 77)");
    assert_eq!(drawn, bare, "what is drawn is a cache");
    // a current given another seed after the draw does not read the old seed's draws
    let reseeded = Current { seed: 78, ..drawn.clone() };
    for k in -2..25 {
        let seeded: [f64; 3] = std::array::from_fn(|i| cfbs::seeded::gaussian(77, k, 100 + i as u64));
        assert_eq!(drawn.white(k), seeded, "period {k}");
        assert_eq!(bare.white(k), seeded, "period {k}");
        let other: [f64; 3] = std::array::from_fn(|i| cfbs::seeded::gaussian(78, k, 100 + i as u64));
        assert_eq!(reseeded.white(k), other, "period {k} of the new seed");
    }
    // the driving gain formed at the draw is the formula's, and a current whose parameters
    // changed after the draw has its own
    let gain = |c: &Current, tau: f64| c.sigma * (2.0 / tau).sqrt() / c.period.sqrt();
    assert_eq!(drawn.gain(30.0), gain(&drawn, 30.0));
    for changed in [
        Current {
            sigma: 0.02,
            ..drawn.clone()
        },
        Current {
            period: 0.05,
            ..drawn.clone()
        },
        Current {
            tau: Some(10.0),
            ..drawn.clone()
        },
    ] {
        let tau = changed.tau.expect("a Gauss-Markov part");
        assert_eq!(changed.gain(tau), gain(&changed, tau), "{changed:?}");
        assert_ne!(changed.gain(tau), drawn.gain(30.0), "{changed:?}");
    }
}
