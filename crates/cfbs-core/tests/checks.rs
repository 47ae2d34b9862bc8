//! The checks are checked: every comparison each check makes is pinned by an input just
//! past and just short of its tolerance, on synthetic samples and traces and on the toy
//! system of `common`, so that a disabled comparison, a loosened tolerance or a wrong
//! figure fails here (docs/MUTANTS.md: cargo-mutants over `src/checks` uses these tests).

mod common;

use cfbs_core::checks::lyapunov_derivative::{self, derivative_at, rounding_floor, rounding_floor_to, sample_holds, DerivativeSample};
use cfbs_core::checks::switching::{worst_rise, RESET_TOLERANCE};
use cfbs_core::checks::trace_monotone::{self, largest_rise};
use cfbs_core::checks::zeno::{self, max_in_window};
use cfbs_core::checks::{
    perturbed_state, trace_tolerance, CheckResult, Status, DERIVATIVE_TOLERANCE, TRACE_ABS_TOLERANCE, TRACE_REL_TOLERANCE,
};
use cfbs_core::sim::trace::{Activation, Switch, Trace};
use common::{Mode, Toy};
use serde_json::Value;

fn sample(vdot: f64, w: f64) -> DerivativeSample {
    DerivativeSample {
        t: 0.0,
        vdot,
        w,
        scale: w,
        residual: (vdot + w).abs() / w,
        rounding_floor: 0.0,
    }
}

fn figure(r: &CheckResult, key: &str) -> f64 {
    r.figures[key].as_f64().unwrap_or_else(|| panic!("{key}: {:?}", r.figures[key]))
}

// ---------------------------------------------------------------- tolerances

#[test]
fn the_tolerances_are_what_the_docs_say() {
    assert_eq!(DERIVATIVE_TOLERANCE, 1e-9);
    assert_eq!(TRACE_REL_TOLERANCE, 1e-9);
    assert_eq!(TRACE_ABS_TOLERANCE, 1e-12);
    assert_eq!(RESET_TOLERANCE, 1e-12);
    assert_eq!(trace_tolerance(0.0), 1e-12);
    assert_eq!(trace_tolerance(2.0), 2e-9 + 1e-12);
    assert_eq!(trace_tolerance(-2.0), 2e-9 + 1e-12, "of |V|");
}

// ---------------------------------------------------------------- lyapunov_derivative

#[test]
fn a_derivative_residual_just_past_the_tolerance_fails_and_just_short_passes() {
    assert!(sample_holds(&sample(-1.0, 1.0)));
    assert!(sample_holds(&sample(-1.0 + 0.5e-9, 1.0)), "just inside");
    assert!(!sample_holds(&sample(-1.0 + 2e-9, 1.0)), "just outside, above");
    assert!(!sample_holds(&sample(-1.0 - 2e-9, 1.0)), "just outside, below");
    assert!(!sample_holds(&sample(-(1.0 - 1e-4), 1.0)), "a 1e-4 gain error");
    // the bound scales with the larger of the scale and W
    let big_scale = DerivativeSample {
        scale: 10.0,
        ..sample(-1.0 + 5e-9, 1.0)
    };
    assert!(sample_holds(&big_scale), "5e-9 is within 1e-9 of a scale of 10");
    let big_w = DerivativeSample {
        scale: 0.1,
        ..sample(-10.0 + 5e-9, 10.0)
    };
    assert!(sample_holds(&big_w), "5e-9 is within 1e-9 of W = 10");
    // a rounding floor admits what it covers, and no more
    let floor = DerivativeSample {
        rounding_floor: 1e-6,
        ..sample(-1.0 + 0.9e-6, 1.0)
    };
    assert!(sample_holds(&floor));
    assert!(!sample_holds(&DerivativeSample {
        rounding_floor: 1e-6,
        ..sample(-1.0 + 1.1e-6, 1.0)
    }));
    // V' > 0 is never accepted, whatever W says
    let rising = DerivativeSample {
        vdot: 1e-6,
        w: -1e-6,
        scale: 1e-6,
        residual: 0.0,
        ..sample(0.0, 1.0)
    };
    assert!(!sample_holds(&rising), "V' = 1e-6 > 0 with V' + W = 0");
    let tiny_rise = DerivativeSample {
        vdot: 0.5e-9,
        w: -0.5e-9,
        scale: 1.0,
        residual: 0.0,
        ..sample(0.0, 1.0)
    };
    assert!(sample_holds(&tiny_rise), "V' within the bound of 0");
}

#[test]
fn the_exact_derivative_is_the_chain_rule_along_the_field() {
    let sys = Toy::new(3.0);
    let mode = Mode { behavior: 1, target: 0.0 };
    // e = x - f = 0.5: V = e^2, V' = 2 e x' = 2 * 0.5 * (-1.5) = -1.5, W = 2 * 3 * 0.25 = 1.5
    let s = derivative_at(&sys, &mode, 7.0, &[1.0, 0.5, 4.0]);
    assert_eq!(s.t, 7.0);
    assert!((s.vdot + 1.5).abs() < 1e-15, "{s:?}");
    assert!((s.w - 1.5).abs() < 1e-15, "{s:?}");
    assert!((s.scale - 1.5).abs() < 1e-15, "only x moves: {s:?}");
    assert!(s.residual < 1e-15 && s.rounding_floor == 0.0, "{s:?}");
    assert!(sample_holds(&s));
    // a claimed decrease 1e-4 too large: residual 1e-4, and a rounding floor far below it
    let wrong = Toy {
        k_claimed: 3.0 * (1.0 + 1e-4),
        ..Toy::new(3.0)
    };
    let s = derivative_at(&wrong, &mode, 0.0, &[1.0, 0.5, 0.0]);
    assert!((s.residual - 1e-4 / (1.0 + 1e-4)).abs() < 1e-12, "relative to W, the larger: {s:?}");
    assert!(s.rounding_floor > 0.0 && s.rounding_floor < 1e-12, "{s:?}");
    assert!(!sample_holds(&s));
    // a field with a bias: V' = 2 e (x' ) with x' = -k e + 0.1
    let biased = Toy {
        bias: 0.1,
        ..Toy::new(3.0)
    };
    let s = derivative_at(&biased, &mode, 0.0, &[1.0, 0.5, 0.0]);
    assert!((s.vdot - 2.0 * 0.5 * (-1.5 + 0.1)).abs() < 1e-15, "{s:?}");
    assert!((s.scale - s.vdot.abs()).abs() < 1e-15);
    assert!(!sample_holds(&s));
    // at the target nothing moves: V' = W = 0 and the residual is 0, not 0/0
    let s = derivative_at(&sys, &mode, 0.0, &[0.5, 0.5, 0.0]);
    assert_eq!(
        (s.vdot, s.w, s.scale, s.residual, s.rounding_floor),
        (0.0, 0.0, 0.0, 0.0, 0.0),
        "{s:?}"
    );
}

/// The states a loop says `V` does not read enter `V'` as one dual evaluation: where the
/// loop is right the sample is the one without the hint, bit for bit; where it is wrong
/// `V'` is still exact and only the scale shrinks, so a failing sample still fails.
#[test]
fn a_hint_of_what_v_ignores_changes_nothing_when_right_and_loosens_nothing_when_wrong() {
    let mode = Mode { behavior: 1, target: 0.0 };
    let states = [[1.0, 0.5, 4.0], [0.3, -0.2, -1.5], [2.0, 2.0, 0.7], [-1.0, 0.25, 0.0]];
    let moving = Toy {
        r_rate: -0.5,
        ..Toy::new(3.0)
    };
    let hinted = Toy {
        ignores: vec![2, 7],
        ..moving.clone()
    };
    for z in states {
        let plain = derivative_at(&moving, &mode, 0.0, &z);
        assert_eq!(derivative_at(&hinted, &mode, 0.0, &z), plain, "{z:?}");
        assert!(sample_holds(&plain), "{plain:?}");
    }
    // V reads r after all: V' = 2 e x' + r_weight r r', whatever the hint
    let reads = Toy {
        r_weight: 0.6,
        ..moving.clone()
    };
    let wrongly = Toy {
        ignores: vec![2],
        ..reads.clone()
    };
    for z in states {
        let (plain, hint) = (derivative_at(&reads, &mode, 0.0, &z), derivative_at(&wrongly, &mode, 0.0, &z));
        let e = z[0] - z[1];
        let exact = 2.0 * e * (-3.0 * e) + 0.6 * z[2] * (-0.5 * z[2]);
        assert!((hint.vdot - exact).abs() <= 1e-15 * (1.0 + exact.abs()), "{z:?}: {hint:?}");
        assert!((hint.vdot - plain.vdot).abs() <= 1e-15 * (1.0 + exact.abs()), "{z:?}");
        assert!(
            hint.scale <= plain.scale && hint.residual >= plain.residual,
            "{hint:?} against {plain:?}"
        );
        if z[2] != 0.0 {
            assert!(!sample_holds(&plain) && !sample_holds(&hint), "{z:?}: {hint:?}");
        }
    }
    // only r moves: its term is the whole of V' and of the scale
    let s = derivative_at(&wrongly, &mode, 0.0, &[0.5, 0.5, 2.0]);
    assert_eq!((s.vdot, s.scale), (-1.2, 1.2), "0.6 r r' = 0.6 * 2 * -1: {s:?}");
}

#[test]
fn where_the_first_order_terms_vanish_the_second_order_floor_holds() {
    // e = 1e-10 on x = 1e4: 64 eps sum |..| |z| ~ 1e-19 is below (1e3 eps (1 + 1e4))^2 ~ 5e-18
    let sys = Toy {
        k_claimed: 1.0 + 1e-3,
        ..Toy::new(1.0)
    };
    let mode = Mode { behavior: 0, target: 1e4 };
    let z = [1e4 + 1e-10, 1e4, 0.0];
    let expected = (1e3 * f64::EPSILON * (1.0 + z[0])).powi(2);
    let floor = rounding_floor(&sys, &mode, 0.0, &z);
    assert!((floor - expected).abs() <= 1e-12 * expected, "{floor} vs {expected}");
    let s = derivative_at(&sys, &mode, 0.0, &z);
    assert!(
        s.residual > DERIVATIVE_TOLERANCE && s.rounding_floor == floor && sample_holds(&s),
        "{s:?}"
    );
}

#[test]
fn at_the_rounding_level_the_floor_decides() {
    // e = 1e-12 on x = 1e4: the residual of the cancellation x - f is rounding, not a defect
    let sys = Toy {
        k_claimed: 1.0 + 1e-3,
        ..Toy::new(1.0)
    };
    let mode = Mode { behavior: 0, target: 1e4 };
    let x = 1e4 + 1e-8;
    let s = derivative_at(&sys, &mode, 0.0, &[x, 1e4, 0.0]);
    assert!(s.residual > DERIVATIVE_TOLERANCE, "{s:?}");
    // floor = 64 eps sum_j (|dV'/dz_j| + |dW/dz_j|) |z_j| with dV'/dx = -2 k e, dW/dx = 2 k' e
    let e = x - 1e4;
    let expected = 64.0 * f64::EPSILON * ((2.0 * e + 2.0 * (1.0 + 1e-3) * e) * x + (2.0 * e + 2.0 * (1.0 + 1e-3) * e) * 1e4);
    let floor = rounding_floor(&sys, &mode, 0.0, &[x, 1e4, 0.0]);
    assert!((floor - expected).abs() <= 1e-6 * expected, "{floor} vs {expected}");
    // the sample sums the floor only until it covers the residual
    let needed = (s.vdot + s.w).abs();
    assert!(
        s.rounding_floor >= needed && s.rounding_floor <= floor * (1.0 + 1e-12),
        "{} against {needed} and the whole floor {floor}",
        s.rounding_floor
    );
    assert!(sample_holds(&s), "{s:?}");
    let r = lyapunov_derivative::check("B1", &[s, sample(-1.0, 1.0)], "states");
    assert!(r.passed, "{}", r.summary);
    assert_eq!(r.figures["rounding_level_samples"], Value::from(1));
    assert!(r.summary.contains("1 states within their rounding floor"), "{}", r.summary);
    // the same defect where the error is not rounding: caught
    let s = derivative_at(&sys, &mode, 0.0, &[1e4 + 1.0, 1e4, 0.0]);
    assert!(!sample_holds(&s), "{s:?}");
}

#[test]
fn the_derivative_check_counts_and_reports_its_failures() {
    let good = [sample(-1.0, 1.0), sample(-2.0, 2.0), sample(-1e-7, 1e-7)];
    let r = lyapunov_derivative::check("B1", &good, "states");
    assert!(r.passed && !r.fails() && r.status == Status::Passed, "{}", r.summary);
    assert_eq!(
        r.figures["rounding_level_samples"],
        Value::from(0),
        "exact samples are not rounding"
    );
    assert_eq!(r.name, "lyapunov_derivative");
    assert_eq!(r.behavior.as_deref(), Some("B1"));
    assert_eq!(r.figures["samples"], Value::from(3));
    assert_eq!(r.figures["failures"], Value::from(0));
    assert!(r.summary.starts_with("V' = -W at all 3 states"), "{}", r.summary);
    let mut bad = good.to_vec();
    bad.push(DerivativeSample {
        t: 4.5,
        ..sample(-1.0 + 1e-3, 1.0)
    });
    bad.push(DerivativeSample {
        t: 2.5,
        ..sample(-1.0 + 1e-6, 1.0)
    });
    let r = lyapunov_derivative::check("B2", &bad, "states");
    assert!(!r.passed && r.fails() && r.status == Status::Failed);
    assert_eq!(r.figures["failures"], Value::from(2));
    assert_eq!(figure(&r, "first_failure_t"), 4.5);
    assert!((figure(&r, "max_relative_residual") - 1e-3).abs() < 1e-12);
    assert!((figure(&r, "max_relative_residual_w_gt_1e-6") - 1e-3).abs() < 1e-12);
    assert!(r.summary.contains("fails at 2 of 5"), "{}", r.summary);
    assert!(r.summary.contains("at t = 4.500000"), "the worst one: {}", r.summary);
    // a failure with a floor below |V' + W| is not at the rounding level
    let small = DerivativeSample {
        rounding_floor: 1e-7,
        ..sample(-1e-4, 2e-4)
    };
    let r = lyapunov_derivative::check("B1", &[small], "states");
    assert!(!r.passed);
    assert_eq!(r.figures["rounding_level_samples"], Value::from(0));
    assert_eq!(figure(&r, "max_relative_residual"), 0.5);
    // the largest residual where W > 1e-6 leaves out the tiny sample
    let tiny = DerivativeSample {
        t: 0.0,
        ..sample(-1e-7 * (1.0 - 1e-10), 1e-7)
    };
    let r = lyapunov_derivative::check("B1", &[sample(-1.0, 1.0), tiny], "states");
    assert_eq!(figure(&r, "max_relative_residual_w_gt_1e-6"), 0.0);
    assert!(figure(&r, "max_relative_residual") > 0.0);
    assert!(figure(&r, "max_vdot") == -1e-7 * (1.0 - 1e-10));
    // W exactly 1e-6 is not "clear of rounding"; a residual exactly at the tolerance is not
    // "at the rounding level"
    let edge = DerivativeSample {
        t: 0.0,
        ..sample(-1e-6 * (1.0 - 1e-3), 1e-6)
    };
    let at_tolerance = DerivativeSample {
        residual: DERIVATIVE_TOLERANCE,
        rounding_floor: 1.0,
        ..sample(-1.0, 1.0)
    };
    let r = lyapunov_derivative::check("B1", &[edge, at_tolerance], "states");
    assert_eq!(figure(&r, "max_relative_residual_w_gt_1e-6"), 1e-9);
    assert_eq!(r.figures["rounding_level_samples"], Value::from(0));
    // no samples: not a pass
    let r = lyapunov_derivative::check("B1", &[], "states");
    assert!(!r.passed && r.summary.contains("no states"), "{}", r.summary);
}

// ---------------------------------------------------------------- synthetic traces

/// A trace of one behavior-0 activation with values `v` at rows 0, 1, 2, ...
fn trace_of(v: &[f64]) -> Trace {
    let n = v.len();
    Trace {
        state_names: vec!["x".into()],
        behavior_names: vec!["B1".into(), "B2".into()],
        t: (0..n).map(|k| k as f64).collect(),
        segment: vec![0; n],
        z: vec![0.0; n],
        v: v.iter().flat_map(|&x| [x, 0.0]).collect(),
        activations: vec![Activation {
            behavior: 0,
            segment: 0,
            t_start: 0.0,
            row_start: 0,
            row_end: n,
        }],
        ..Trace::default()
    }
}

#[test]
fn a_v_that_rises_just_past_the_tolerance_fails_and_just_short_passes() {
    let v = 2.0;
    let tol = trace_tolerance(v + 1e-9);
    let under = trace_of(&[v, v - 1.0, v - 1.0 + 0.5 * tol, v - 1.5]);
    let r = trace_monotone::check(&under, 0);
    assert!(r.passed, "{}", r.summary);
    assert!((figure(&r, "rise_over_tolerance") - 0.5).abs() < 1e-3, "{}", r.summary);
    let over = trace_of(&[v, v - 1.0, v - 1.0 + 2.0 * tol, v - 1.5]);
    let r = trace_monotone::check(&over, 0);
    assert!(!r.passed, "{}", r.summary);
    assert_eq!(figure(&r, "max_rise_t"), 2.0);
    assert!((figure(&r, "rise_over_tolerance") - 2.0).abs() < 1e-3);
    assert!(r.summary.contains("at t = 2.000000"), "{}", r.summary);
    assert_eq!(r.figures["activations"], Value::from(1));
    // the rise is above the running minimum, not the previous value
    let (rise, at) = largest_rise(&trace_of(&[3.0, 1.0, 1.5, 2.0, 0.0]), 0, 0..5);
    assert_eq!((rise, at), (1.0, 3));
    let (rise, at) = largest_rise(&trace_of(&[3.0, 2.0, 1.0]), 0, 0..3);
    assert_eq!((rise, at), (0.0, 0));
    // only the rows given: a rise outside them is not seen
    let (rise, _) = largest_rise(&trace_of(&[0.0, 5.0, 4.0, 3.0]), 0, 1..4);
    assert_eq!(rise, 0.0);
    // the tolerance is relative to the largest V of the activation
    let big = trace_of(&[1e6, 1e6 - 1.0, 1e6 - 1.0 + 5e-4]);
    assert!(trace_monotone::check(&big, 0).passed, "5e-4 < 1e-9 * 1e6");
    let big = trace_of(&[1e6, 1e6 - 1.0, 1e6 - 1.0 + 2e-3]);
    assert!(!trace_monotone::check(&big, 0).passed, "2e-3 > 1e-9 * 1e6");
    // a behavior never active
    let r = trace_monotone::check(&under, 1);
    assert!(r.summary.contains("never active"), "{}", r.summary);
    assert_eq!(r.figures["activations"], Value::from(0));
}

#[test]
fn the_worst_activation_is_reported() {
    let mut t = trace_of(&[1.0, 1.0 + 1e-6, 0.5, 0.5 + 1e-3, 0.1]);
    t.activations = vec![
        Activation {
            behavior: 0,
            segment: 0,
            t_start: 0.0,
            row_start: 0,
            row_end: 2,
        },
        Activation {
            behavior: 1,
            segment: 1,
            t_start: 2.0,
            row_start: 2,
            row_end: 2,
        },
        Activation {
            behavior: 0,
            segment: 2,
            t_start: 2.0,
            row_start: 2,
            row_end: 5,
        },
    ];
    let r = trace_monotone::check(&t, 0);
    assert!(!r.passed);
    assert_eq!(r.figures["activations"], Value::from(2));
    // of two activations with the same ratio, the first is reported
    let mut tie = trace_of(&[1.0, 1.5, 1.0, 1.5]);
    tie.activations = vec![
        Activation {
            behavior: 0,
            segment: 0,
            t_start: 0.0,
            row_start: 0,
            row_end: 2,
        },
        Activation {
            behavior: 0,
            segment: 1,
            t_start: 2.0,
            row_start: 2,
            row_end: 4,
        },
    ];
    assert_eq!(figure(&trace_monotone::check(&tie, 0), "max_rise_t"), 1.0);
    assert_eq!(figure(&r, "max_rise_t"), 3.0, "the larger ratio: {}", r.summary);
    assert!((figure(&r, "max_rise") - 1e-3).abs() < 1e-12);
}

#[test]
fn a_start_value_that_rises_once_fails_the_switching_comparison() {
    let v = 2.0;
    let tol = trace_tolerance(v);
    assert_eq!(worst_rise(&[(0.0, v), (10.0, v), (20.0, v - 1.0)]), None);
    assert_eq!(worst_rise(&[(0.0, v), (10.0, v + 0.5 * tol)]), None);
    assert_eq!(worst_rise(&[(0.0, v), (10.0, v + 2.0 * tol)]).map(|(k, _)| k), Some(1));
    assert_eq!(worst_rise(&[]), None);
    assert_eq!(worst_rise(&[(0.0, 1.0)]), None);
    let once = [(0.0, 3.0), (10.0, 2.0), (20.0, 1.0), (30.0, 1.5), (40.0, 0.5)];
    let (k, rise) = worst_rise(&once).unwrap();
    assert_eq!(k, 3);
    assert!((rise - 0.5).abs() < 1e-15);
    // the largest of two rises, wherever it is
    let twice = [(0.0, 1.0), (1.0, 3.0), (2.0, 0.0), (3.0, 0.5)];
    assert_eq!(worst_rise(&twice), Some((1, 2.0)));
    let twice = [(0.0, 1.0), (1.0, 1.5), (2.0, 0.0), (3.0, 2.5)];
    assert_eq!(worst_rise(&twice), Some((3, 2.5)));
    // of two equal rises, the first
    let tie = [(0.0, 1.0), (1.0, 2.0), (2.0, 0.0), (3.0, 1.0)];
    assert_eq!(worst_rise(&tie), Some((1, 1.0)));
}

#[test]
fn the_perturbation_is_the_documented_seeded_normal() {
    let z = [1.0, -2.0, 3.0];
    let scale = [0.5, 0.0, 2.0];
    for row in [0usize, 7, 12345] {
        let p = perturbed_state(&z, &scale, row);
        for i in 0..3 {
            let g = cfbs_core::seeded::gaussian_pair(0x5eed, row as i64, (i / 2) as u64)[i % 2];
            assert_eq!(p[i], z[i] + scale[i] * g, "row {row}, entry {i}");
        }
        assert_eq!(p[1], -2.0, "a zero scale does not move its entry");
    }
    assert_ne!(perturbed_state(&z, &scale, 1), perturbed_state(&z, &scale, 2), "seeded by the row");
    assert_ne!(
        perturbed_state(&[0.0; 3], &[1.0; 3], 3),
        vec![0.0; 3],
        "a perturbation of 0 moves it"
    );
}

/// The pair's two legs are independent standard normals, the first [`gaussian`]'s value
/// (to the sine/cosine's ulp): moments and correlation over 40,000 draws.
#[test]
fn a_seeded_pair_is_two_independent_standard_normals() {
    use cfbs_core::seeded::{gaussian, gaussian_pair};
    let n = 40_000;
    let (mut sum, mut sq, mut cross) = ([0.0f64; 2], [0.0f64; 2], 0.0f64);
    for k in 0..n {
        let g = gaussian_pair(0x5eed, k, 3);
        let first = gaussian(0x5eed, k, 3);
        assert!(
            (g[0] - first).abs() <= 4.0 * f64::EPSILON * first.abs().max(1.0),
            "draw {k}: {g:?} against {first}"
        );
        for l in 0..2 {
            sum[l] += g[l];
            sq[l] += g[l] * g[l];
        }
        cross += g[0] * g[1];
    }
    let n = n as f64;
    for l in 0..2 {
        let mean = sum[l] / n;
        let var = sq[l] / n - mean * mean;
        // (standard errors: 0.005 for the mean, 0.007 for the variance)
        assert!(
            mean.abs() < 0.025 && (var - 1.0).abs() < 0.035,
            "leg {l}: mean {mean}, variance {var}"
        );
    }
    let corr = cross / n;
    assert!(corr.abs() < 0.025, "the legs correlate: {corr}");
}

#[test]
fn the_window_count_is_the_largest_number_of_switches_in_any_window() {
    assert_eq!(max_in_window(&[], 1.0), 0);
    assert_eq!(max_in_window(&[5.0], 1.0), 1);
    assert_eq!(max_in_window(&[0.0, 0.5, 0.9, 2.0], 1.0), 3);
    assert_eq!(max_in_window(&[0.0, 1.0, 2.0], 1.0), 1, "half-open windows");
    assert_eq!(max_in_window(&[0.0, 5.0, 5.1, 5.2, 5.3, 9.0], 1.0), 4);
}

/// A trace with switches at `times` over `[0, t_end]`.
fn switching_trace(times: &[f64], t_end: f64) -> Trace {
    Trace {
        behavior_names: vec!["B1".into(), "B2".into()],
        t: vec![0.0, t_end],
        switches: times
            .iter()
            .enumerate()
            .map(|(k, &t)| Switch {
                t,
                from: ["B1", "B2"][k % 2].into(),
                to: ["B2", "B1"][k % 2].into(),
                v_at_start: 0.0,
            })
            .collect(),
        ..Trace::default()
    }
}

#[test]
fn a_dwell_just_under_the_minimum_fails_in_either_direction() {
    let ok = zeno::check(&switching_trace(&[5.0, 10.0, 15.0], 20.0), 5.0, 10.0);
    assert!(ok.passed, "{}", ok.summary);
    assert_eq!(figure(&ok, "min_time_between_switches"), 5.0);
    assert_eq!(ok.figures["switches"], Value::from(3));
    assert_eq!(ok.figures["max_switches_in_window"], Value::from(2));
    assert_eq!(figure(&ok, "window_bound"), 3.0);
    assert!(ok.summary.contains("smallest time between switches 5.000 s"), "{}", ok.summary);
    // B1 -> B2 after 4.99 s (the first gap, from the mission start)
    let r = zeno::check(&switching_trace(&[4.99, 10.0], 20.0), 5.0, 10.0);
    assert!(!r.passed, "{}", r.summary);
    // B2 -> B1 after 4.99 s
    let r = zeno::check(&switching_trace(&[5.0, 9.99], 20.0), 5.0, 10.0);
    assert!(!r.passed, "{}", r.summary);
    assert!((figure(&r, "min_time_between_switches") - 4.99).abs() < 1e-12);
    // and B1 -> B2 again, later
    let r = zeno::check(&switching_trace(&[5.0, 10.0, 14.99], 20.0), 5.0, 10.0);
    assert!(!r.passed);
    // a gap within 1e-9 of the dwell is the dwell (event location), 1e-6 short is not
    assert!(zeno::check(&switching_trace(&[5.0 - 1e-10], 20.0), 5.0, 10.0).passed);
    assert!(!zeno::check(&switching_trace(&[5.0 - 1e-6], 20.0), 5.0, 10.0).passed);
    // the gaps are measured from the trace's first time
    let mut late = switching_trace(&[7.0], 20.0);
    late.t[0] = 3.0;
    assert!(!zeno::check(&late, 5.0, 10.0).passed, "4 s after a start at 3 s");
    // no switch at all: passes, with no gap to report
    let r = zeno::check(&switching_trace(&[], 20.0), 5.0, 10.0);
    assert!(r.passed && r.summary.contains("n/a"), "{}", r.summary);
}

#[test]
fn the_window_figures_and_a_run_stopped_for_zeno() {
    // switches 0.5 s apart against a 0.5 s dwell: 5 in a 2.1 s window, bound 1 + 2.1/0.5
    let r = zeno::check(&switching_trace(&[1.0, 1.5, 2.0, 2.5, 3.0], 5.0), 0.5, 2.1);
    assert!(r.passed, "{}", r.summary);
    assert_eq!(r.figures["max_switches_in_window"], Value::from(5));
    assert!((figure(&r, "window_bound") - 5.2).abs() < 1e-12);
    assert_eq!(figure(&r, "window"), 2.1);
    assert_eq!(figure(&r, "min_dwell"), 0.5);
    assert!(r.summary.contains("at most 5 in any 2.1 s window"), "{}", r.summary);
    let mut stopped = switching_trace(&[5.0], 20.0);
    stopped.stopped_early = Some("stopped after 1000 switches".into());
    let r = zeno::check(&stopped, 5.0, 10.0);
    assert!(!r.passed && r.summary.starts_with("Zeno: stopped after"), "{}", r.summary);
}

/// The floor summed only as far as a sample needs it: the whole floor when it falls short
/// of what is needed (so a residual above it still fails), else a part of it that reaches
/// what is needed.
#[test]
fn the_partial_floor_reaches_what_is_needed_or_is_the_whole_floor() {
    let sys = Toy {
        k_claimed: 1.0 + 1e-3,
        ..Toy::new(1.0)
    };
    let mode = Mode { behavior: 0, target: 1e4 };
    let z = [1e4 + 1e-8, 1e4, 3.0];
    let floor = rounding_floor(&sys, &mode, 0.0, &z);
    for fraction in [1e-6, 0.3, 0.9, 1.0 - 1e-9] {
        let needed = fraction * floor;
        let partial = rounding_floor_to(&sys, &mode, 0.0, &z, needed);
        assert!(
            partial >= needed && partial <= floor * (1.0 + 1e-12),
            "{partial} for {needed} of {floor}"
        );
    }
    for fraction in [1.0 + 1e-9, 2.0, f64::INFINITY] {
        let partial = rounding_floor_to(&sys, &mode, 0.0, &z, fraction * floor);
        assert!((partial - floor).abs() <= 1e-12 * floor, "{partial} is not the floor {floor}");
    }
}

#[test]
fn a_residual_the_whole_floor_covers_is_covered_by_the_part_summed() {
    // k' = 1.09 against k = 1 at e = 1e-8 on x = 1e4: |V' + W| = (k' - k) e^2 lies above
    // the floor's first term (x's, the largest |z_j|) and within the whole floor (x's and
    // f's), so the partial sum must go on past its first term to the residual
    let sys = Toy {
        k_claimed: 1.09,
        ..Toy::new(1.0)
    };
    let mode = Mode { behavior: 0, target: 1e4 };
    let z = [1e4 + 1e-8, 1e4, 0.0];
    let s = derivative_at(&sys, &mode, 0.0, &z);
    let e = z[0] - z[1];
    let first = 64.0 * f64::EPSILON * (2.0 * e + 2.0 * 1.09 * e) * z[0];
    let floor = rounding_floor(&sys, &mode, 0.0, &z);
    let needed = (s.vdot + s.w).abs();
    assert!(
        s.residual > DERIVATIVE_TOLERANCE && first < needed && needed <= floor,
        "the construction: first term {first}, residual {needed}, whole floor {floor}"
    );
    assert!(s.rounding_floor >= needed, "{} against {needed}", s.rounding_floor);
    assert!(sample_holds(&s), "{s:?}");
}

#[test]
fn a_v_that_is_not_finite_fails_the_trace_and_switching_checks() {
    // from x = 1e200, V = w/2 (x - f)^2 overflows to inf at every row of every activation:
    // "never rose" and "non-increasing" compare infinities (inf - inf is NaN, and NaN > tol
    // is false), so without a look at the values both checks passed
    let m = common::mission(Toy::new(2.0), &[(0, 0.0, 5.0), (1, 1.0, 5.0), (0, 0.0, 5.0)], 1e200, 2.0);
    let trace = m.simulate().unwrap();
    assert!(trace.v(0, 0).is_infinite());
    for b in 0..2 {
        let r = trace_monotone::check(&trace, b);
        assert!(!r.passed && r.status == Status::Failed, "{}", r.summary);
        assert!(r.summary.contains("not a finite number"), "{}", r.summary);
        let r = cfbs_core::checks::switching::check(&m, &trace, b);
        assert!(!r.passed && r.status == Status::Failed, "{}", r.summary);
        assert!(r.summary.contains("is inf"), "{}", r.summary);
    }
    // the same mission from x = -1 passes both
    let m = common::mission(Toy::new(2.0), &[(0, 0.0, 5.0), (1, 1.0, 5.0), (0, 0.0, 5.0)], -1.0, 2.0);
    let trace = m.simulate().unwrap();
    assert!(trace_monotone::check(&trace, 0).passed);
    assert!(cfbs_core::checks::switching::check(&m, &trace, 0).passed);
}
