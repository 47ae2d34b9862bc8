//! The figures draw only signals the trace has: a name it lacks (a misspelt state, say)
//! makes the figures fail with the name, instead of drawing a gap; behaviors are asked
//! for by their type.

use cfbs::report::figures::Columns;
use cfbs::vehicles::second_order::closed_loop::SecondOrderBehavior;
use cfbs::vehicles::second_order::scenario::SecondOrderScenario;

#[test]
fn a_signal_the_trace_lacks_fails_the_figure_by_name() {
    let scn = cfbs::parse_scenario(cfbs::scenario::SECOND_ORDER_PAPER, "paper.toml").unwrap();
    let m = &scn.get::<SecondOrderScenario>().unwrap().mission;
    let trace = m.simulate().unwrap();
    let c = Columns::new(m, &trace);
    assert!(c.get("x1").iter().all(|v| v.is_finite()));
    assert!(c.all_found("fig.png").is_ok());
    assert!(c.ran(SecondOrderBehavior::B1) && c.ran(SecondOrderBehavior::B2));
    let b1_only = c.only_in("x1c", SecondOrderBehavior::B1);
    assert!((0..c.t.len()).all(|k| b1_only[k].is_nan() != c.is(k, SecondOrderBehavior::B1)));
    // a misspelt name
    assert!(c.get("x1_c").iter().all(|v| v.is_nan()));
    assert!(c.at("V_B3", 0).is_nan());
    let e = c.all_found("fig.png").unwrap_err().to_string();
    assert!(e.contains("fig.png") && e.contains("\"x1_c\"") && e.contains("\"V_B3\""), "{e}");
}

/// `envelope.png` draws each coefficient's share of its certified half-width: the
/// certificates a run is judged on hold every row (no share above 1), and a box halved
/// around the same centres is left by the run (shares above 1) — what the figure shows
/// where a run leaves its envelope.
#[test]
fn the_envelope_figure_measures_the_run_against_its_certified_box() {
    use cfbs::vehicles::auv::controller::AuvBehavior;
    use cfbs::vehicles::auv::scenario::AuvScenario;
    let scn = cfbs::load_scenario(std::path::Path::new("scenarios/auv_b2_attitude.toml")).unwrap();
    let m = &scn.get::<AuvScenario>().unwrap().mission;
    let trace = m.simulate().unwrap();
    let sets = cfbs::certify::robust_certificate_sets(&m.system);
    let certs = cfbs::checks::robust::narrowest_holding(m, &trace, &sets);
    let c = Columns::new(m, &trace);
    let cert = certs[1].as_ref().expect("B2 has a certificate");
    let peak = |cert: &cfbs::checks::robust::RobustCertificate| {
        cfbs::report::envelope::shares(m, &trace, &c, AuvBehavior::B2, cert)
            .iter()
            .flat_map(|(_, v)| v.iter().copied().filter(|x| x.is_finite()))
            .fold(0.0f64, f64::max)
    };
    let held = peak(cert);
    assert!(held > 0.3 && held <= 1.0 + 1e-9, "{held}");
    let mut narrow = cert.clone();
    for b in &mut narrow.boxes {
        b.1 *= 0.5;
    }
    assert!(peak(&narrow) > 1.5, "{}", peak(&narrow));
    let dir = tempfile::tempdir().unwrap();
    let file = cfbs::report::envelope::draw_envelope(dir.path(), m, &trace, &certs).unwrap();
    assert_eq!(file.as_deref(), Some("envelope.png"));
    assert!(std::fs::metadata(dir.path().join("envelope.png")).unwrap().len() > 10_000);
}
