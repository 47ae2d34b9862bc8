//! The yaw command of (4.21) against its printed form. The two solutions are
//! `psi = atan2(b, a) +- arccos(c / |(a, b)|)`; the command is the one with forward (or, when
//! reversing, backward) surge nearest the filtered `psi_c`, unwrapped next to it, and it
//! falls back (clipped arccos) where `|c| > |(a, b)|`. The controller forms it from sines and
//! cosines with one arc tangent; here the printed form, with its own arc tangent, arccos and
//! unwrapping, is the oracle: for the value, the body-frame velocity, the fallback flag and,
//! in dual numbers along a random direction, the derivative the checks differentiate.
#![allow(clippy::disallowed_methods)] // (the platform's functions are a reference or a test input here)

use cfbs::real::Real;
use cfbs::vehicles::auv::attitude::{Rotation, Tilt};
use cfbs::vehicles::auv::controller::{yaw_command, MIN_HORIZONTAL_SPEED};
use num_dual::Dual64;
use proptest::prelude::*;
use std::f64::consts::PI;

/// The printed form: `(command, body velocity, clipped)`, or `None` where the choice is
/// within `margin` of a tie (two candidates about as near, or a surge about 0), where
/// rounding may pick either.
fn printed<T: Real>(phi: T, theta: T, psi_c: T, v: T, u: [T; 3], reverse: bool) -> Option<(T, [T; 3], bool)> {
    let tilt = Tilt::new(phi, theta);
    let Tilt { sf, cf, st, ct, .. } = tilt;
    let a = sf * st * u[0] + cf * u[1];
    let b = sf * st * u[1] - cf * u[0];
    let c = v - sf * ct * u[2];
    let norm = (a * a + b * b).sqrt();
    assert!(norm.value() >= MIN_HORIZONTAL_SPEED, "drawn above the speed bound");
    let ratio = c / norm;
    let clipped = ratio.value().abs() > 1.0;
    let delta = if clipped {
        T::c(if ratio.value() > 0.0 { 0.0 } else { PI })
    } else {
        ratio.acos()
    };
    let base = b.atan2(a);
    let mut cands: Vec<(T, [T; 3], f64, f64)> = Vec::new();
    for cand in [base + delta, base - delta] {
        let body = Rotation::with_heading(tilt, cand).ned_to_body(u);
        let surge = if reverse { -body[0].value() } else { body[0].value() };
        let k = ((psi_c.value() - cand.value()) / (2.0 * PI)).round();
        let unwrapped = cand + T::c(2.0 * PI * k);
        cands.push((unwrapped, body, surge, (unwrapped.value() - psi_c.value()).abs()));
    }
    let margin = 1e-6;
    if cands.iter().any(|c| c.2.abs() < margin) {
        return None;
    }
    let forward: Vec<_> = cands.iter().filter(|c| c.2 > 0.0).collect();
    let pool: Vec<_> = if forward.is_empty() { cands.iter().collect() } else { forward };
    if pool.len() == 2 && (pool[0].3 - pool[1].3).abs() < margin {
        return None;
    }
    let best = pool.iter().min_by(|x, y| x.3.total_cmp(&y.3)).expect("a candidate");
    Some((best.0, best.1, clipped))
}

fn inputs() -> impl Strategy<Value = ([f64; 5], [f64; 3], bool, [f64; 8])> {
    (
        [-1.2..1.2f64, -1.2..1.2f64, -12.0..12.0f64, -1.5..1.5f64, 0.0..1.0f64],
        [-2.0..2.0f64, -2.0..2.0f64, -1.0..1.0f64],
        any::<bool>(),
        prop::array::uniform8(-1.0..1.0f64),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn the_yaw_command_is_the_printed_forms_solution(
        ([phi, theta, psi_c, v, _], u, reverse, dir) in inputs()
    ) {
        let dual = |x: f64, k: usize| Dual64::new(x, dir[k]);
        let (phi_d, theta_d, psi_d, v_d) = (dual(phi, 0), dual(theta, 1), dual(psi_c, 2), dual(v, 3));
        let u_d = [dual(u[0], 4), dual(u[1], 5), dual(u[2], 6)];
        let tilt = Tilt::new(phi_d, theta_d);
        let Tilt { sf, cf, st, .. } = tilt;
        let (a, b) = (sf * st * u_d[0] + cf * u_d[1], sf * st * u_d[1] - cf * u_d[0]);
        prop_assume!(a.re.hypot(b.re) >= MIN_HORIZONTAL_SPEED + 1e-3);
        let (cmd, body, clipped) = yaw_command(&Rotation::with_heading(tilt, psi_d), psi_d, v_d, u_d, reverse);
        let Some((want, want_body, want_clipped)) = printed(phi_d, theta_d, psi_d, v_d, u_d, reverse) else {
            return Ok(());
        };
        prop_assert_eq!(clipped, want_clipped);
        prop_assert!((cmd.re - want.re).abs() < 1e-9, "command {} against the printed {}", cmd.re, want.re);
        prop_assert!((cmd.re - psi_c).abs() <= PI + 1e-12, "not unwrapped next to psi_c: {} from {}", cmd.re, psi_c);
        for i in 0..3 {
            prop_assert!((body[i].re - want_body[i].re).abs() < 1e-9, "body velocity {i}: {} against {}", body[i].re, want_body[i].re);
        }
        // the derivative, away from the arccos's vertical tangent at |ratio| = 1
        let c = v_d - sf * tilt.ct * u_d[2];
        let ratio = (c.re / a.re.hypot(b.re)).abs();
        if !(0.999..=1.001).contains(&ratio) {
            let tol = 1e-7 * (1.0 + want.eps.abs());
            prop_assert!((cmd.eps - want.eps).abs() < tol, "derivative {} against the printed {}", cmd.eps, want.eps);
        }
    }
}
