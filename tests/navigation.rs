//! Navigation in the loop: the triangle and surface-following missions with the controller
//! on the filter's estimate pass every check and the filter is consistent; each navigation
//! fault fails `navigation_consistency`; the filter's Jacobians (its error dynamics and
//! every sensor's measurement model) are the derivatives of the nonlinear models they
//! linearize; the consistency tests reject what they must; and a bad `[navigation]` table
//! is refused with the field named.

use cfbs::checks::{CheckId, CheckResult};
use cfbs::fault::Fault;
use cfbs::navigation::attitude::Attitude;
use cfbs::navigation::consistency::ChiSquareTest;
use cfbs::navigation::dvl::Dvl;
use cfbs::navigation::eskf::{ErrorState, Eskf, ImuModel, Nominal, DBA, DBG, DP, DTH, DV};
use cfbs::navigation::lbl::Lbl;
use cfbs::navigation::pressure::Pressure;
use cfbs::navigation::sensor::{Aiding, Reading};
use cfbs::report::{RunReport, RunVerdict};
use cfbs::scenario::Files;
use cfbs::{load_scenario, parse_scenario_with};
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::path::Path;

const TRIANGLE: &str = "scenarios/auv_triangle_nav.toml";
const SURFACE: &str = "scenarios/auv_surface_nav.toml";

fn run(file: &str, faults: &[Fault]) -> RunReport {
    let scn = load_scenario(Path::new(file)).expect("the scenario reads");
    cfbs::run_scenario(&scn, file, faults, None).expect("the run completes")
}

fn check(r: &RunReport, id: CheckId) -> &CheckResult {
    r.checks
        .iter()
        .find(|c| c.name == id)
        .unwrap_or_else(|| panic!("no {id} in\n{}", r.markdown()))
}

#[test]
fn both_missions_with_navigation_in_the_loop_pass_and_the_filter_is_consistent() {
    for (file, perfect) in [(TRIANGLE, "scenarios/auv_triangle.toml"), (SURFACE, "scenarios/auv_surface.toml")] {
        let r = run(file, &[]);
        // every stability and navigation claim holds; the certified bounds are wider than
        // the default tolerances (docs/CHECKS.md, mission_outcome)
        assert_eq!(r.verdict, RunVerdict::NotVerified, "{}", r.markdown());
        let others: Vec<_> = r.checks.iter().filter(|c| c.name != "mission_outcome").cloned().collect();
        assert_eq!(RunVerdict::of(&others), RunVerdict::Passed, "{}", r.markdown());
        let nav = check(&r, CheckId::NavigationConsistency);
        assert!(nav.passed, "{}", nav.summary);
        for part in ["nees", "pressure", "attitude", "dvl", "lbl"] {
            let f = &nav.figures[part];
            assert!(f["samples"].as_u64().unwrap() > 100, "{file}: {part} has too few samples: {f}");
            assert_eq!(f["passed"], true, "{file}: {part}: {f}");
        }
        assert!(check(&r, CheckId::BiasConvergence).passed);
        // the navigation error is a departure the robust checks judge, within the budget of
        // the filter's own standard deviations
        assert!(r.checks.iter().any(|c| c.name == CheckId::IssTrace && c.passed));
        assert!(r.checks.iter().filter(|c| c.name == CheckId::DisturbanceBudget).all(|c| c.passed));
        assert!(r.checks.iter().any(|c| c.name == CheckId::DisturbanceBudget));
        // tracking on the estimate is close to tracking on the truth
        let with = r.mission.as_ref().unwrap();
        let without = run(perfect, &[]);
        let without = without.mission.as_ref().unwrap();
        let behavior = if file == TRIANGLE { "B1" } else { "B3" };
        let (a, b) = (&with.tracking[behavior], &without.tracking[behavior]);
        assert!(
            a[&cfbs::outcome::Signal::Horizontal].max < 2.0,
            "{file}: {:?}",
            a[&cfbs::outcome::Signal::Horizontal]
        );
        assert!(
            a[&cfbs::outcome::Signal::Depth].max < b[&cfbs::outcome::Signal::Depth].max + 0.5,
            "{file}: {:?} vs {:?}",
            a[&cfbs::outcome::Signal::Depth],
            b[&cfbs::outcome::Signal::Depth]
        );
    }
}

#[test]
fn each_navigation_fault_fails_navigation_consistency() {
    for f in [Fault::NavIgnoreGyroBias, Fault::NavFlipDvlBeam] {
        let r = run(TRIANGLE, &[f]);
        let c = check(&r, f.caught_by());
        assert_eq!(c.name, CheckId::NavigationConsistency);
        assert!(!c.passed, "{f} not caught: {}", c.summary);
        assert_eq!(r.verdict, RunVerdict::Failed);
    }
    // an overconfident filter also breaks the premise of the navigation error's budget
    let r = run(TRIANGLE, &[Fault::NavIgnoreGyroBias]);
    assert!(
        r.checks.iter().any(|c| c.name == CheckId::DisturbanceBudget && c.fails()),
        "{}",
        r.markdown()
    );
    let r = run(TRIANGLE, &[Fault::NavFlipDvlBeam]);
    let dvl = &check(&r, CheckId::NavigationConsistency).figures["dvl"];
    assert_eq!(dvl["passed"], false, "the flipped beam shows in the DVL's own innovations: {dvl}");
}

#[test]
fn a_run_too_short_for_the_nees_test_is_not_verified() {
    let text = std::fs::read_to_string(TRIANGLE).unwrap().replace("t_end = 600.0", "t_end = 0.05");
    let scn = parse(&text).unwrap();
    let r = cfbs::run_scenario(&scn, "short.toml", &[], None).unwrap();
    let c = check(&r, CheckId::NavigationConsistency);
    assert_eq!(c.status, cfbs::checks::Status::OutsideAssumptions, "{}", c.summary);
    assert_ne!(r.verdict, RunVerdict::Passed);
}

#[test]
fn navigation_faults_need_a_navigation_table() {
    let scn = load_scenario(Path::new("scenarios/auv_triangle.toml")).unwrap();
    let e = cfbs::run_scenario(&scn, "t.toml", &[Fault::NavFlipDvlBeam], None).unwrap_err();
    assert!(e.to_string().contains("[navigation]"), "{e}");
}

fn nominal(p: [f64; 3], v: [f64; 3], att: [f64; 3], b: [f64; 6]) -> Nominal {
    Nominal {
        p: Vector3::from(p),
        v: Vector3::from(v),
        q: UnitQuaternion::from_euler_angles(att[0], att[1], att[2]),
        ba: Vector3::new(b[0], b[1], b[2]),
        bg: Vector3::new(b[3], b[4], b[5]),
    }
}

/// `x (+) dx`: the true state whose error from `x` is `dx` (`q = q_hat (x) Exp(dtheta)`).
fn plus(x: &Nominal, dx: &ErrorState) -> Nominal {
    let v3 = |o: usize| Vector3::new(dx[o], dx[o + 1], dx[o + 2]);
    Nominal {
        p: x.p + v3(DP),
        v: x.v + v3(DV),
        q: x.q * UnitQuaternion::from_scaled_axis(v3(DTH)),
        ba: x.ba + v3(DBA),
        bg: x.bg + v3(DBG),
    }
}

fn state() -> impl Strategy<Value = (Nominal, [f64; 15])> {
    (
        prop::array::uniform3(-30.0f64..30.0),
        prop::array::uniform3(-1.0f64..1.0),
        (-0.8f64..0.8, -0.8f64..0.8, -3.1f64..3.1),
        prop::array::uniform6(-0.01f64..0.01),
        prop::array::uniform15(-1.0f64..1.0),
    )
        .prop_map(|(p, v, (r, pi, y), b, d)| (nominal([p[0], p[1], p[2] + 40.0], v, [r, pi, y], b), d))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every sensor's Jacobian is the derivative of its measurement model on the error
    /// state: `h(x (+) e dx) - h(x) = e H dx + O(e^2)`, checked at two step sizes.
    #[test]
    fn measurement_jacobians_are_derivatives((x, d) in state()) {
        let lbl = Lbl::new(vec![[40.0, 25.0, 3.0], [-40.0, 25.0, 3.0], [-40.0, -25.0, 3.0], [40.0, -25.0, 3.0]]);
        let sensors: Vec<Box<dyn Aiding>> =
            vec![Box::new(Pressure::default()), Box::new(Attitude::default()), Box::new(Dvl::default()), Box::new(lbl)];
        let dx = ErrorState::from_column_slice(&d);
        for s in &sensors {
            let parts: Vec<usize> = match s.id() {
                cfbs::navigation::sensor::SensorId::Pressure => vec![0],
                _ if s.id() == cfbs::navigation::sensor::SensorId::Attitude => vec![0, 1, 2],
                _ => vec![0, 1, 2, 3],
            };
            let reading = Reading { values: vec![0.1; parts.len()], parts };
            let at = s.linearize(&x, &reading);
            let mut errors = Vec::new();
            for eps in [1e-4, 1e-5] {
                let moved = s.linearize(&plus(&x, &(dx * eps)), &reading);
                let fd = (&at.residual - &moved.residual) / eps;
                let lin = &at.jacobian * dx;
                errors.push((fd - lin).amax());
            }
            let scale = (&at.jacobian * dx).amax().max(1e-6);
            // a first-order error: it shrinks with the step (and is small against H dx)
            prop_assert!(errors[1] <= 1e-3 * scale + 1e-9, "{:?}: {:?} (scale {scale})", s.id(), errors);
        }
    }

    /// The error dynamics the covariance is propagated with are the derivative of the
    /// mechanization: propagating `x_hat` and `x_hat (+) dx` with the same IMU output gives
    /// errors `F dx + O(|dx|^2)`.
    #[test]
    fn error_dynamics_are_the_mechanizations_derivative((x, d) in state(), f in prop::array::uniform3(-2.0f64..2.0), w in prop::array::uniform3(-0.3f64..0.3)) {
        let imu = ImuModel { accel_noise: 0.0, gyro_noise: 0.0, accel_walk: 0.0, gyro_walk: 0.0 };
        let (f, w) = (Vector3::from(f) + Vector3::new(0.0, 0.0, -9.81), Vector3::from(w));
        let h = 0.01;
        let eps = 1e-5;
        let dx = ErrorState::from_column_slice(&d) * eps;
        let mut hat = Eskf { x: x.clone(), p: nalgebra::SMatrix::identity(), imu };
        let mut truth = Eskf { x: plus(&x, &dx), p: nalgebra::SMatrix::identity(), imu };
        hat.predict(&f, &w, h);
        truth.predict(&f, &w, h);
        // the filter's F, as Sola (2017) eq. 237 states it; with P = I and no noise the
        // filter's covariance after the step is F F^T
        let mut fx = nalgebra::SMatrix::<f64, 15, 15>::identity();
        let r = x.q.to_rotation_matrix().into_inner();
        let (fb, wb) = (f - x.ba, w - x.bg);
        let i3 = nalgebra::Matrix3::identity();
        fx.fixed_view_mut::<3, 3>(DP, DV).copy_from(&(i3 * h));
        fx.fixed_view_mut::<3, 3>(DV, DTH).copy_from(&(-r * cfbs::navigation::eskf::skew(&fb) * h));
        fx.fixed_view_mut::<3, 3>(DV, DBA).copy_from(&(-r * h));
        let turn = UnitQuaternion::from_scaled_axis(wb * h).to_rotation_matrix().into_inner();
        fx.fixed_view_mut::<3, 3>(DTH, DTH).copy_from(&turn.transpose());
        fx.fixed_view_mut::<3, 3>(DTH, DBG).copy_from(&(-i3 * h));
        prop_assert!((fx * fx.transpose() - hat.p).amax() < 1e-12, "the filter propagates P with this F");
        // and F is the error's own first-order propagation: what is left is of order h^2
        // (a sign error in any block of F leaves 2 h |dx| or more)
        let left = (hat.error(&truth.x) - fx * dx).amax();
        prop_assert!(left < 2e-3 * eps, "{left:e} against h eps = {:e}", h * eps);
    }
}

#[test]
fn the_chi_square_test_rejects_overconfident_and_overcautious_filters() {
    let ok = ChiSquareTest::new(1000.0, 1000.0, 250, 0.01).unwrap();
    assert!(ok.passed(), "{ok:?}");
    assert!(ok.lower < 1.0 && ok.upper > 1.0);
    assert!(!ChiSquareTest::new(1300.0, 1000.0, 250, 0.01).unwrap().passed(), "overconfident");
    assert!(!ChiSquareTest::new(700.0, 1000.0, 250, 0.01).unwrap().passed(), "overcautious");
    assert!(ChiSquareTest::new(0.0, 0.0, 0, 0.01).is_none(), "no samples, no verdict");
}

fn parse(text: &str) -> Result<cfbs::Scenario, cfbs::scenario::ScenarioError> {
    parse_scenario_with(text, "t.toml", Files::Folder(Path::new("scenarios")))
}

#[test]
fn a_bad_navigation_table_is_refused_with_its_field_named() {
    let base = std::fs::read_to_string(TRIANGLE).unwrap();
    assert!(parse(&base).is_ok());
    for (from, to, field) in [
        ("seed = 5", "seed = 5\n[navigation.dvl]\nsigma = nan", "navigation.dvl.sigma"),
        (
            "seed = 5",
            "seed = 5\n[navigation.pressure]\nrate = -1.0",
            "navigation.pressure.rate",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.imu]\ngyro_bias = inf",
            "navigation.imu.gyro_bias_deg",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.dvl]\nbeam_angle = 95.0",
            "navigation.dvl.beam_angle_deg",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.attitude]\ndropout = 1.0",
            "navigation.attitude.dropout",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.checks]\nsignificance = 0.7",
            "navigation.checks.significance",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.checks]\nnees_batches = 1",
            "navigation.checks.nees_batches",
        ),
        ("seed = 5", "seed = 5\nwarp_drive = true", "navigation"),
        (
            "seed = 5",
            "seed = 5\n[navigation.dvl]\nmax_range = 1e300",
            "navigation.dvl.max_range",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.altimeters]\nmax_range = 1e300",
            "navigation.altimeters.max_range",
        ),
        (
            "seed = 5",
            "seed = 5\n[navigation.imu]\naccel_noise = 1e200",
            "navigation.imu.accel_noise",
        ),
        ("seed = 5", "seed = 5\nseafloor_depth = 1e300", "navigation.seafloor_depth"),
        (
            "[40.0, 25.0, 3.0], [-40.0",
            "[1e300, 25.0, 3.0], [-40.0",
            "navigation.lbl.transponders[0][0]",
        ),
        (
            "transponders = [[40.0, 25.0, 3.0], [-40.0, 25.0, 3.0], [-40.0, -25.0, 3.0], [40.0, -25.0, 3.0]]",
            "transponders = []",
            "navigation.lbl.transponders",
        ),
        ("[navigation]", "[environment.noise]\nposition = 0.1\n[navigation]", "navigation"),
    ] {
        assert!(base.contains(from), "{from}");
        let e = parse(&base.replacen(from, to, 1)).err().unwrap_or_else(|| panic!("accepted: {to}"));
        assert!(e.field.starts_with(field), "{to}: field {} ({})", e.field, e.reason);
    }
}

#[test]
fn the_trace_holds_truth_estimate_and_three_sigma() {
    let scn = load_scenario(Path::new(TRIANGLE)).unwrap();
    let s = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().unwrap();
    let trace = s.mission.simulate().unwrap();
    let err = trace.state_index("nav_err_n").unwrap();
    let sd = trace.state_index("nav_sigma_n").unwrap();
    let outside = (0..trace.len())
        .filter(|&k| {
            let z = trace.state(k);
            z[err].abs() > 3.0 * z[sd]
        })
        .count();
    // the north error is within 3 sigma at all but a few per cent of the rows
    assert!((outside as f64) < 0.05 * trace.len() as f64, "{outside} of {}", trace.len());
    assert!(trace.state_index("nav_bg_z_hat").is_some() && trace.state_index("nav_nis_dvl").is_some());
}

/// The body rates the controller reads are the gyro's step mean less the bias estimate,
/// compared with the step's end: the sigma the trace states for them (and the navigation
/// budget reads) includes the mean's lag of half the rate's change over the step, so their
/// errors standardized by it have a mean square of 1 (without the lag: 1.44-1.80 for `r`).
#[test]
fn the_rate_sigma_holds_the_step_means_lag() {
    let scn = load_scenario(Path::new(TRIANGLE)).unwrap();
    let s = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().unwrap();
    let trace = s.mission.simulate().unwrap();
    for q in ["p", "q", "r"] {
        let (err, sd) = (
            trace.state_index(&format!("nav_err_{q}")).unwrap(),
            trace.state_index(&format!("nav_sigma_{q}")).unwrap(),
        );
        let ratios: Vec<f64> = (0..trace.len())
            .map(|k| trace.state(k))
            .filter(|z| z[sd] > 0.0)
            .map(|z| (z[err] / z[sd]).powi(2))
            .collect();
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        assert!((0.9..=1.1).contains(&mean), "{q}: e^2/sigma^2 = {mean}");
    }
}

/// A trace holding only a navigation block (at offset 0), `rows` rows 1 s apart, with the
/// NEES of row `k` given by `nees(k)`.
fn nees_trace(rows: usize, nees: impl Fn(usize) -> f64) -> cfbs::sim::trace::Trace {
    let names = cfbs::navigation::columns::names();
    let n = names.len();
    let mut z = vec![0.0; rows * n];
    for k in 0..rows {
        z[k * n + cfbs::navigation::columns::NEES] = nees(k);
    }
    cfbs::sim::trace::Trace {
        state_names: names,
        t: (0..rows).map(|k| k as f64).collect(),
        segment: vec![0; rows],
        z,
        ..Default::default()
    }
}

#[test]
fn an_inconsistency_cannot_widen_its_own_nees_bounds() {
    let cfg = cfbs::navigation::config::ConsistencyConfig::default();
    // consistent: NEES 15 on average, alternating around it
    let ok = nees_trace(1000, |k| if k % 2 == 0 { 12.0 } else { 18.0 });
    assert!(cfbs::navigation::consistency::nees(&ok, 0, &cfg).unwrap().passed());
    // a filter wildly overconfident during one tenth of the run, consistent otherwise: the
    // spread of the batch means it causes must not stretch the bounds around its own mean
    let bad = nees_trace(1000, |k| if k < 100 { 1.5e7 } else { 15.0 });
    let t = cfbs::navigation::consistency::nees(&bad, 0, &cfg).unwrap();
    assert!(!t.passed(), "{t:?}");
    // the batch means' reported bounds keep the cap: within one sample's spread of 1
    assert!(
        t.batch_means.1 < 1.0 + 4.0 * cfbs::navigation::consistency::MAX_BATCH_SPREAD,
        "{t:?}"
    );
}

/// An error the sensors observe slowly keeps its initial draw for the whole run: NEES/15 at
/// 1.3 in every batch is a consistent filter's run, which bounds from the batches' spread
/// (here none) reject and one sample's bounds accept; beyond those it fails.
#[test]
fn a_run_wide_nees_offset_is_within_one_samples_bounds_and_a_larger_one_fails() {
    let cfg = cfbs::navigation::config::ConsistencyConfig::default();
    let test = |nees15: f64| cfbs::navigation::consistency::nees(&nees_trace(1000, |_| 15.0 * nees15), 0, &cfg).unwrap();
    let offset = test(1.3);
    assert!(offset.passed(), "{offset:?}");
    // the figure is the mean NEES over the state's 15 dimensions, exactly
    for x in [1.0, 1.3, 0.7] {
        let t = test(x);
        assert!(
            (t.normalized - x).abs() < 1e-12 && (t.white.normalized - x).abs() < 1e-12,
            "NEES/15 {x}: {t:?}"
        );
    }
    assert!(offset.normalized > offset.batch_means.1, "{offset:?}");
    for wrong in [2.6, 0.2] {
        let t = test(wrong);
        assert!(!t.passed(), "NEES/15 {wrong}: {t:?}");
    }
}

/// `significance` is the check's false-alarm probability, split over its tests: with the
/// NEES and four sensors, a sum that a single test at 0.01 rejects but one at 0.01 / 5
/// accepts passes the check, and a sum beyond both fails it.
#[test]
fn the_check_splits_its_significance_over_its_tests() {
    use cfbs::navigation::columns as col;
    use cfbs::navigation::sensor::SensorId;
    let cfg = cfbs::navigation::config::ConsistencyConfig::default();
    let rows = 1000;
    let upper = |alpha: f64| ChiSquareTest::new(rows as f64, rows as f64, rows, alpha).unwrap().upper;
    let (single, split) = (upper(cfg.significance), upper(cfg.significance / 5.0));
    assert!(single < split);
    let with_pressure = |nis: f64| {
        let mut trace = nees_trace(rows, |k| if k % 2 == 0 { 12.0 } else { 18.0 });
        let n = trace.state_names.len();
        for k in 0..rows {
            for s in SensorId::ALL {
                let o = k * n + col::sensor(s);
                let value = if s == SensorId::Pressure { nis } else { 1.0 };
                trace.z[o..o + 3].copy_from_slice(&[value, 1.0, (k + 1) as f64]);
            }
        }
        cfbs::navigation::consistency::consistency(&trace, 0, &cfg, &SensorId::ALL)
    };
    let between = with_pressure(0.5 * (single + split));
    assert!(between.passed, "{}", between.summary);
    assert_eq!(between.figures["significance_per_test"], cfg.significance / 5.0);
    assert!(between.figures["pressure"]["normalized"].as_f64().unwrap() > single);
    let beyond = with_pressure(split + 0.01);
    assert!(!beyond.passed, "{}", beyond.summary);
}

#[test]
fn a_sensor_without_innovations_leaves_the_check_not_verified_not_passed() {
    use cfbs::checks::Status;
    use cfbs::navigation::columns as col;
    use cfbs::navigation::sensor::SensorId;
    let cfg = cfbs::navigation::config::ConsistencyConfig::default();
    let rows = 1000;
    let run = |lbl_innovations: bool| {
        let mut trace = nees_trace(rows, |k| if k % 2 == 0 { 12.0 } else { 18.0 });
        let n = trace.state_names.len();
        for k in 0..rows {
            for s in SensorId::ALL {
                if s == SensorId::Lbl && !lbl_innovations {
                    continue;
                }
                let o = k * n + col::sensor(s);
                trace.z[o..o + 3].copy_from_slice(&[1.0, 1.0, (k + 1) as f64]);
            }
        }
        cfbs::navigation::consistency::consistency(&trace, 0, &cfg, &SensorId::ALL)
    };
    let all = run(true);
    assert_eq!(all.status, Status::Passed, "{}", all.summary);
    let silent = run(false);
    assert!(!silent.passed, "{}", silent.summary);
    assert_eq!(silent.status, Status::OutsideAssumptions, "{}", silent.summary);
    assert!(silent.summary.contains("lbl"), "{}", silent.summary);
}

/// The regularized lower incomplete gamma function `P(a, x)`, written here apart from the
/// library the checks use (series below `a + 1`, Lentz's continued fraction above).
fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let log_front = a * libm::log(x) - x - libm::lgamma(a);
    if x < a + 1.0 {
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        while term.abs() > sum.abs() * 1e-17 {
            n += 1.0;
            term *= x / n;
            sum += term;
        }
        libm::exp(libm::log(sum) + log_front)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let (mut c, mut d) = (1.0 / tiny, 1.0 / b);
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            d = if d.abs() < tiny { tiny } else { d };
            c = b + an / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        1.0 - libm::exp(log_front) * h
    }
}

/// The `p`-quantile of chi-square(`k`), by bisection on [`gamma_p`].
fn chi_square_quantile(k: f64, p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, k + 50.0 * (2.0 * k).sqrt() + 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if gamma_p(k / 2.0, mid / 2.0) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The chi-square bounds are the quantiles of the test's own degrees of freedom, pinned to
/// 1e-9 against quantiles computed here: a test one degree of freedom off moves them by
/// more (4.6e-6 at 6,001 degrees of freedom).
#[test]
fn chi_square_bounds_are_the_quantiles_of_their_degrees_of_freedom() {
    for (dof, significance) in [
        (1.0, 0.05),
        (3.0, 0.01),
        (4.0, 0.002),
        (15.0, 0.002),
        (6001.0, 0.002),
        (18003.0, 0.002),
    ] {
        let t = ChiSquareTest::new(dof * 1.01, dof, 1, significance).unwrap();
        let lower = chi_square_quantile(dof, significance / 2.0) / dof;
        let upper = chi_square_quantile(dof, 1.0 - significance / 2.0) / dof;
        assert!((t.lower - lower).abs() <= 1e-9 * lower, "dof {dof}: lower {} vs {lower}", t.lower);
        assert!((t.upper - upper).abs() <= 1e-9 * upper, "dof {dof}: upper {} vs {upper}", t.upper);
        assert!((t.normalized - 1.01).abs() < 1e-15);
        // one degree of freedom off is outside that
        let off = chi_square_quantile(dof + 1.0, significance / 2.0) / (dof + 1.0);
        assert!((off - lower).abs() > 1e-9 * lower, "dof {dof}");
    }
}

/// Each sensor's NIS test counts its measurement's dimension per innovation (pressure 1,
/// attitude 3, the DVL's four beams, the four LBL ranges of this scenario), and its bounds
/// are the quantiles of the total it reports.
#[test]
fn each_nis_test_has_its_sensors_degrees_of_freedom() {
    let r = run(TRIANGLE, &[]);
    let c = check(&r, CheckId::NavigationConsistency);
    let significance = c.figures["significance_per_test"].as_f64().unwrap();
    for (sensor, dim) in [("pressure", 1.0), ("attitude", 3.0), ("dvl", 4.0), ("lbl", 4.0)] {
        let f = &c.figures[sensor];
        let (dof, samples) = (f["dof"].as_f64().unwrap(), f["samples"].as_f64().unwrap());
        assert!(samples > 100.0, "{sensor}: {f}");
        assert_eq!(dof, dim * samples, "{sensor}: {f}");
        let lower = chi_square_quantile(dof, significance / 2.0) / dof;
        assert!((f["lower"].as_f64().unwrap() - lower).abs() <= 1e-9 * lower, "{sensor}: {f}");
    }
    // the NEES: 15 degrees of freedom a sample (the error state's dimension), its white
    // bounds those of 15 times the samples, and its run bounds one chi-square(15)/15 sample's
    let f = &c.figures["nees"];
    let samples = f["samples"].as_f64().unwrap();
    let white = chi_square_quantile(15.0 * samples, significance / 2.0) / (15.0 * samples);
    let got = f["white_samples_bounds"][0].as_f64().unwrap();
    assert!((got - white).abs() <= 1e-9 * white, "{f}: {got} vs {white}");
    let one = chi_square_quantile(15.0, significance / 2.0) / 15.0;
    assert!((f["lower"].as_f64().unwrap() - one).abs() <= 1e-9 * one, "{f}");
}
