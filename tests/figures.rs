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
