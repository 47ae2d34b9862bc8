//! The examples/ vehicle (a heave vehicle its author wrote outside the crate, through the
//! public traits only) gets every check and its certificates from the public API: on a
//! perfect model every check passes; under a current the robust checks judge it; a planted
//! defect (the backstepping term dropped) is caught.

#[allow(dead_code)]
#[path = "../examples/depth_vehicle.rs"]
mod depth_vehicle;

use cfbs::checks::Status;
use cfbs::system::{Behavior, Structured};
use depth_vehicle::{mission, vehicle, verify, HeaveBehavior, HeaveVehicle};

#[test]
fn the_users_vehicle_passes_every_check_and_is_certified() {
    let sys = vehicle();
    for &b in HeaveBehavior::ALL {
        assert!(cfbs::kernel::verify::structure_holds(&sys.structure(b)).is_ok(), "{b:?}");
    }
    let certs = cfbs::certify::robust_certificates(&sys);
    assert!(certs.iter().all(Option::is_some), "both dissipation inequalities proved");
    let r = verify(&mission(vehicle()));
    assert_eq!(r.len(), 13, "{r:#?}");
    for c in &r {
        assert_eq!(c.status, Status::Passed, "{}: {}", c.name, c.summary);
    }
    assert_eq!(cfbs::report::RunVerdict::of(&r), cfbs::report::RunVerdict::Passed);
}

#[test]
fn under_a_current_the_robust_checks_judge_the_users_vehicle() {
    let r = verify(&mission(HeaveVehicle {
        current: 0.05,
        ..vehicle()
    }));
    for c in &r {
        let judged = c.status == Status::Passed || c.covered_by.is_some();
        assert!(judged, "{}: {}", c.name, c.summary);
    }
    assert!(r
        .iter()
        .any(|c| c.name.as_str().starts_with("lyapunov") && c.status == Status::OutsideAssumptions));
    assert_eq!(cfbs::report::RunVerdict::of(&r), cfbs::report::RunVerdict::Passed);
}

#[test]
fn a_defect_in_the_users_controller_is_caught() {
    let r = verify(&mission(HeaveVehicle {
        drop_backstepping: true,
        ..vehicle()
    }));
    let failed: Vec<&str> = r.iter().filter(|c| c.fails()).map(|c| c.name.as_str()).collect();
    // the identity catches it; the loop without the term still decays faster than the
    // certified rate, so the robust checks rightly pass
    assert!(failed.contains(&"lyapunov_derivative"), "{failed:?}");
    assert_eq!(cfbs::report::RunVerdict::of(&r), cfbs::report::RunVerdict::Failed);
}
