//! The kernel's pieces, one by one, each pinned to exact values: rationals and the exact
//! LDL^T (with a property test that every witness is a real counter-example and every
//! "definite" verdict holds on random vectors), the rate checks, the structures, the
//! envelope, the claims a gain set gives, evidence, verdicts and texts, the gains reader and
//! the certificate reader's limits.

use cfbs_derivations::auv::envelope;
use cfbs_derivations::GainSet;
use cfbs_derivations::{check, derive, names as builtin};
use cfbs_kernel::certificate::{self, read, Problem, ReadError};
use cfbs_kernel::claim::{ClaimId, ClaimKind, Name};
use cfbs_kernel::envelope::Unbounded;
use cfbs_kernel::gains::{self, BadNumber};
use cfbs_kernel::rate;
use cfbs_kernel::rational::{self, definiteness, Definiteness, QMatrix, Q};
use cfbs_kernel::statement::Subject;
use cfbs_kernel::verify::{evaluate, structure_holds, Evidence, Verdict};
use cfbs_kernel::{FieldError, NotShown};
use num_traits::{One, Signed, Zero};
use proptest::prelude::*;
use serde_json::{json, Value};

fn q(s: &str) -> Q {
    rational::parse(s).unwrap()
}

fn m(rows: &[&[&str]]) -> QMatrix {
    rows.iter().map(|r| r.iter().map(|x| q(x)).collect()).collect()
}

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(path)
}

fn paper_text() -> String {
    std::fs::read_to_string(root("scenarios/gains/paper.toml")).unwrap()
}

fn paper() -> GainSet {
    cfbs_derivations::from_toml(&paper_text()).unwrap()
}

#[test]
fn errors_display_their_field_and_reason() {
    assert_eq!(FieldError::new("a.b", "why").to_string(), "a.b: why");
    assert_eq!(FieldError::new("b", "why").within("a").to_string(), "a.b: why");
    assert_eq!(NotShown::new("no").to_string(), "no");
    let r = ReadError {
        field: "claims[0].id".into(),
        reason: "bad".into(),
    };
    assert_eq!(r.to_string(), "claims[0].id: bad");
    let p = Problem {
        at: "auv/zeno".into(),
        reason: "missing".into(),
    };
    assert_eq!(p.to_string(), "auv/zeno: missing");
    let b = BadNumber {
        expected: "a number".into(),
    };
    assert_eq!(b.to_string(), "expected a number");
    let u = Unbounded { coefficient: "X".into() };
    assert_eq!(u.to_string(), "the envelope does not bound X");
    assert!("auv/B9/zeno".parse::<ClaimId>().unwrap_err().to_string().contains("not a claim id"));
}

#[test]
fn rationals_parse_print_and_compute_exactly() {
    assert_eq!(q("+1.5"), Q::new(3.into(), 2.into()));
    assert_eq!(q("-0.5e1"), Q::from_integer((-5).into()));
    assert_eq!(q("1/-2"), Q::new((-1).into(), 2.into()));
    assert_eq!(q(" 7 "), Q::from_integer(7.into()));
    assert_eq!(q(".5"), Q::new(1.into(), 2.into()));
    assert_eq!(q("5."), Q::from_integer(5.into()));
    assert_eq!(q("1E2"), Q::from_integer(100.into()));
    for bad in ["", ".", "1.2.3", "1e", "e5", "1/", "/2", "1/0", "0x10", "1,5", "--1", "1e+", "1 2"] {
        assert!(rational::parse(bad).is_none(), "{bad:?}");
    }
    assert_eq!(rational::to_string(&q("-6/4")), "-3/2");
    assert_eq!(rational::to_string(&q("12")), "12");
    assert_eq!(rational::to_f64(&q("1/4")), 0.25);
    assert_eq!(rational::to_f64(&q("-3/8")), -0.375);
    assert!(rational::to_f64(&q("1e400")).is_nan());
    assert!(rational::to_f64(&q("-1e400")).is_nan());
    // the nearest f64, not the quotient of the two rounded integers (which is an ulp off
    // here, 1.539915426006527), and a value whose denominator alone is beyond f64's range
    assert_eq!(rational::to_f64(&q("15190200933143598459/9864308569553361059")), 1.5399154260065269);
    assert_eq!(rational::to_f64(&q("1e-309")), 1e-309);
    assert_eq!(rational::to_f64(&q("-1e-320")), -1e-320);
    assert_eq!(rational::to_f64(&q("1e-400")), 0.0);
    assert_eq!(rational::from_f64(0.1), q("1/10"));
    assert_eq!(rational::from_f64(-2.5), q("-5/2"));
    assert_eq!(rational::round(0.123456789, 3), q("0.123"));
    assert_eq!(rational::round(-98765.4, 2), q("-99000"));
    let a = m(&[&["1", "2"], &["3", "4"]]);
    let b = m(&[&["0", "1"], &["1", "0"]]);
    assert_eq!(rational::mul(&a, &b), m(&[&["2", "1"], &["4", "3"]]));
    assert_eq!(rational::mul(&b, &a), m(&[&["3", "4"], &["1", "2"]]));
    assert_eq!(rational::transpose(&a), m(&[&["1", "3"], &["2", "4"]]));
    assert_eq!(rational::add_scaled(&a, &b, &q("2")), m(&[&["1", "4"], &["5", "4"]]));
    assert_eq!(rational::add_scaled(&a, &b, &q("-1/2")), m(&[&["1", "3/2"], &["5/2", "4"]]));
    assert_eq!(rational::quad(&a, &[q("1"), q("-1")]), q("0"));
    assert_eq!(rational::quad(&a, &[q("2"), q("1")]), q("4") + q("4") + q("6") + q("4"));
    assert_eq!(rational::zeros(2, 3), vec![vec![Q::zero(); 3]; 2]);
    let r = rational::mul(&m(&[&["1", "2", "3"]]), &m(&[&["1"], &["1"], &["1"]]));
    assert_eq!(r, m(&[&["6"]]));
}

#[test]
fn definiteness_is_decided_with_pivots_and_witnesses() {
    match definiteness(&m(&[&["4", "2"], &["2", "3"]])) {
        Definiteness::PositiveDefinite { min_pivot } => assert_eq!(min_pivot, q("2")),
        d => panic!("{d:?}"),
    }
    match definiteness(&m(&[&["2", "0", "0"], &["0", "5", "0"], &["0", "0", "1/3"]])) {
        Definiteness::PositiveDefinite { min_pivot } => assert_eq!(min_pivot, q("1/3")),
        d => panic!("{d:?}"),
    }
    assert_eq!(definiteness(&m(&[&["1", "1"], &["1", "1"]])), Definiteness::PositiveSemidefinite);
    assert_eq!(definiteness(&m(&[&["0", "0"], &["0", "0"]])), Definiteness::PositiveSemidefinite);
    assert_eq!(definiteness(&m(&[&["1", "2"], &["3", "1"]])), Definiteness::NotSymmetric(1, 0));
    assert_eq!(
        definiteness(&m(&[&["1", "0", "5"], &["0", "1", "0"], &["4", "0", "1"]])),
        Definiteness::NotSymmetric(2, 0)
    );
    for bad in [
        m(&[&["1", "0"], &["0", "-1"]]),
        m(&[&["0", "1"], &["1", "0"]]),
        m(&[&["0", "-1"], &["-1", "0"]]),
        m(&[&["1", "2"], &["2", "1"]]),
        m(&[&["2", "1", "1"], &["1", "0", "0"], &["1", "0", "0"]]),
    ] {
        match definiteness(&bad) {
            Definiteness::Indefinite { witness, value } => {
                assert!(value.is_negative(), "{bad:?}");
                assert_eq!(rational::quad(&bad, &witness), value);
            }
            d => panic!("{bad:?}: {d:?}"),
        }
    }
    assert!(matches!(definiteness(&Vec::new()), Definiteness::PositiveDefinite { .. }));
}

fn small() -> impl Strategy<Value = i64> {
    -4i64..=4
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Whatever the matrix: a witness is a real counter-example; "definite" holds on random
    /// vectors; "semidefinite" is non-negative on them and singular (a zero-pivot direction).
    #[test]
    fn every_verdict_is_true(n in 1usize..5, entries in prop::collection::vec(small(), 25), shift in -3i64..4, vs in prop::collection::vec(prop::collection::vec(small(), 4), 12)) {
        // B B^T - shift I: PSD, PD or indefinite depending on the shift
        let b: Vec<Vec<Q>> = (0..n).map(|i| (0..n).map(|j| Q::from_integer(entries[i * 5 + j].into())).collect()).collect();
        let mut a = rational::mul(&b, &rational::transpose(&b));
        for (i, row) in a.iter_mut().enumerate() {
            row[i] -= Q::from_integer(shift.into());
        }
        match definiteness(&a) {
            Definiteness::Indefinite { witness, value } => {
                prop_assert!(value.is_negative());
                prop_assert_eq!(rational::quad(&a, &witness), value);
            }
            Definiteness::PositiveDefinite { min_pivot } => {
                prop_assert!(min_pivot.is_positive());
                for v in &vs {
                    let v: Vec<Q> = v[..n].iter().map(|x| Q::from_integer((*x).into())).collect();
                    if v.iter().any(|x| !x.is_zero()) {
                        prop_assert!(rational::quad(&a, &v).is_positive());
                    }
                }
            }
            Definiteness::PositiveSemidefinite => {
                for v in &vs {
                    let v: Vec<Q> = v[..n].iter().map(|x| Q::from_integer((*x).into())).collect();
                    prop_assert!(!rational::quad(&a, &v).is_negative());
                }
            }
            Definiteness::NotSymmetric(..) => prop_assert!(false, "symmetric by construction"),
        }
        // the shifted-up matrix B B^T + I is always positive definite
        let mut pd = rational::mul(&b, &rational::transpose(&b));
        for (i, row) in pd.iter_mut().enumerate() {
            row[i] += Q::one();
        }
        let definite = matches!(definiteness(&pd), Definiteness::PositiveDefinite { .. });
        prop_assert!(definite);
    }
}

#[test]
fn rate_checks_decide_exactly_and_say_why() {
    let a = m(&[&["-1", "1"], &["0", "-2"]]);
    let p = m(&[&["1", "0"], &["0", "1"]]);
    let ok = rate::verify(&a, &p, &q("1/2")).unwrap();
    assert!(
        ok.starts_with("exact LDL^T: P > 0, -(A^T P + P A + 2 alpha P) > 0 (smallest pivot "),
        "{ok}"
    );
    let too_fast = rate::verify(&a, &p, &q("1")).unwrap_err();
    assert!(
        too_fast.reason.starts_with("-(A^T P + P A + 2 alpha P) is not PSD: witness v = ["),
        "{too_fast}"
    );
    assert!(rate::verify(&a, &m(&[&["1"]]), &q("1/2"))
        .unwrap_err()
        .reason
        .contains("P must be 2x2"));
    assert!(rate::verify(&a, &m(&[&["1", "0"], &["0"]]), &q("1/2")).is_err());
    assert!(rate::verify(&a, &m(&[&["1", "2"], &["0", "1"]]), &q("1/2"))
        .unwrap_err()
        .reason
        .contains("not symmetric at (1, 0)"));
    assert!(rate::verify(&a, &m(&[&["1", "2"], &["2", "1"]]), &q("1/2"))
        .unwrap_err()
        .reason
        .starts_with("P is not positive definite: witness"));
    // a semidefinite margin is accepted and says so
    let zero = m(&[&["-1", "0"], &["0", "-1"]]);
    let id = m(&[&["1", "0"], &["0", "1"]]);
    assert!(rate::verify(&zero, &id, &q("1")).unwrap().ends_with(">= 0 (singular)"));
    assert!(rate::verify(&zero, &id, &q("101/100")).is_err());
    assert_eq!(rate::describe(&Definiteness::NotSymmetric(0, 1)), "not symmetric at (0, 1)");
    assert_eq!(
        rate::describe(&Definiteness::PositiveSemidefinite),
        "positive semidefinite and singular"
    );
    assert_eq!(
        rate::describe(&Definiteness::PositiveDefinite { min_pivot: q("1") }),
        "positive definite"
    );
    assert_eq!(
        rate::describe(&Definiteness::Indefinite {
            witness: vec![q("1"), q("-1/2")],
            value: q("-3")
        }),
        "witness v = [1, -1/2] gives v^T M v = -3 < 0"
    );
}

#[test]
fn the_augmented_p_pairs_each_loop_with_its_integral_error() {
    let g = paper();
    let st = cfbs_derivations::auv::structure::depth(&g.auv.as_ref().unwrap().behaviors[1]);
    let pt = rate::augmented_p(&st, &rate::Augmentation::uniform(&st, &q("1/10"), &Q::one()));
    let idx = |n: &str| st.names.iter().position(|x| x == n).unwrap();
    for l in ["u", "w", "p", "q", "r"] {
        let (a, b) = (idx(&format!("nu_{l}")), idx(&format!("e_{l}")));
        assert_eq!(pt[a][b], q("1/10"));
        assert_eq!(pt[b][a], q("1/10"));
    }
    let nonzero_off: usize = (0..pt.len())
        .map(|i| (0..pt.len()).filter(|&j| j != i && !pt[i][j].is_zero()).count())
        .sum();
    assert_eq!(nonzero_off, 10);
    for (i, row) in pt.iter().enumerate() {
        assert_eq!(row[i], st.p[i]);
    }
    let env = envelope::sixty(&st).unwrap();
    assert!(
        rate::verify_robust(&st, &env, &rate::Augmentation::uniform(&st, &q("1/100"), &q("0")), &q("1/100"))
            .unwrap_err()
            .reason
            .contains("tau")
    );
    let short = cfbs_kernel::envelope::Envelope {
        boxes: env.boxes[1..].to_vec(),
        statement: env.statement.clone(),
    };
    assert!(
        rate::verify_robust(&st, &short, &rate::Augmentation::uniform(&st, &q("1/100"), &q("1")), &q("1/100"))
            .unwrap_err()
            .reason
            .contains("every coefficient")
    );
    // P~ not positive definite for a huge eps
    assert!(
        rate::verify_robust(&st, &env, &rate::Augmentation::uniform(&st, &q("100"), &q("1")), &q("1/100"))
            .unwrap_err()
            .reason
            .starts_with("P~ is not positive definite")
    );
    // M = base + 2 alpha P~
    let base = rate::robust_base(&st, &env, &rate::Augmentation::uniform(&st, &q("1/50"), &q("1/2")));
    let full = rate::robust_matrix(&st, &env, &rate::Augmentation::uniform(&st, &q("1/50"), &q("1/2")), &q("1/20"));
    let pt = rate::augmented_p(&st, &rate::Augmentation::uniform(&st, &q("1/50"), &Q::one()));
    assert_eq!(full, rational::add_scaled(&base, &pt, &q("1/10")));
}

#[test]
fn the_envelope_bounds_every_coefficient_as_stated() {
    let g = paper();
    let st = cfbs_derivations::auv::structure::trajectory(&g.auv.as_ref().unwrap().behaviors[0], false);
    let env = envelope::sixty(&st).unwrap();
    let expect: &[(&str, &str, &str)] = &[
        ("Cg_n", "0", "1"),
        ("Cg_e", "0", "1"),
        ("A_1", "0", "1"),
        ("A_2", "0", "1"),
        ("A_3", "0", "8661/10000"),
        ("B_1", "0", "1"),
        ("B_2", "0", "1"),
        ("B_3", "5/8", "3/8"),
        ("Omega_11", "1", "0"),
        ("Omega_12", "0", "150017181/100000000"),
        ("Omega_13", "0", "17321/10000"),
        ("Omega_21", "0", "0"),
        ("Omega_22", "3/4", "1/4"),
        ("Omega_23", "0", "8661/10000"),
        ("Omega_31", "0", "0"),
        ("Omega_32", "0", "8661/5000"),
        ("Omega_33", "5/4", "3/4"),
    ];
    assert_eq!(st.sigma.len(), expect.len());
    for ((name, _), ((c, r), (n, ec, er))) in st.sigma.iter().zip(env.boxes.iter().zip(expect)) {
        assert_eq!(name, n);
        assert_eq!((c, r), (&q(ec), &q(er)), "{name}");
    }
    let b2 = cfbs_derivations::auv::structure::depth(&g.auv.as_ref().unwrap().behaviors[1]);
    let env2 = envelope::sixty(&b2).unwrap();
    assert_eq!(b2.sigma[0].0, "ctheta_cphi");
    assert_eq!(env2.boxes[0], (q("5/8"), q("3/8")));
    let mut odd = b2.clone();
    odd.sigma[3].0 = "Z_9".into();
    assert_eq!(envelope::sixty(&odd).unwrap_err().coefficient, "Z_9");
}

#[test]
fn structures_are_the_papers_matrices() {
    let s = cfbs_derivations::second_order::b1(&q("2"), &q("3"), &q("5"), &q("7"));
    assert_eq!(s.names, ["nu1", "nu2", "e"]);
    assert_eq!(s.p, [q("1"), q("7"), q("35")]);
    assert_eq!(s.k, [q("2"), q("3"), q("0")]);
    assert_eq!(s.constant, m(&[&["0", "1", "0"], &["-1/7", "0", "-5"], &["0", "1", "0"]]));
    assert!(s.sigma.is_empty());
    let s = cfbs_derivations::second_order::b2(&q("3"), &q("5"), &q("7"));
    assert_eq!(s.names, ["nu2", "e"]);
    assert_eq!(s.p, [q("7"), q("35")]);
    assert_eq!(s.k, [q("3"), q("0")]);
    assert_eq!(s.constant, m(&[&["0", "-5"], &["1", "0"]]));
    let g = paper();
    let mut gb = g.auv.as_ref().unwrap().behaviors[0].clone();
    gb.p2 = [q("2"), q("3"), q("5"), q("7"), q("11")];
    gb.k_a = q("13");
    for (altitude, depth_gain) in [(false, q("1")), (true, q("13"))] {
        let st = cfbs_derivations::auv::structure::trajectory(&gb, altitude);
        assert_eq!(st.names.len(), 16);
        assert_eq!(st.k[..6], [q("1/5"), q("1/5"), depth_gain, q("1"), q("1"), q("1")]);
        assert_eq!(st.k[6..11], [q("24/5"), q("24/5"), q("24/5"), q("5"), q("4")]);
        assert!(st.k[11..].iter().all(Zero::is_zero));
        assert_eq!(st.p[6..11], gb.p2);
        assert_eq!(st.p[11], q("18"));
        assert_eq!(st.p[15], q("176"));
        assert!(structure_holds(&st).is_ok());
        let s = |name: &str| &st.sigma.iter().find(|(n, _)| n == name).unwrap().1;
        assert_eq!((s("Cg_e")[1][5].clone(), s("Cg_e")[5][1].clone()), (q("1"), q("-1")));
        assert_eq!((s("A_3")[2][6].clone(), s("A_3")[6][2].clone()), (q("1"), q("-1/2")));
        assert_eq!((s("B_2")[1][7].clone(), s("B_2")[7][1].clone()), (q("1"), q("-1/3")));
        assert_eq!((s("Omega_23")[4][10].clone(), s("Omega_23")[10][4].clone()), (q("1"), q("-1/11")));
        assert_eq!(st.constant[6][11], q("-9"));
        assert_eq!(st.constant[11][6], q("1"));
        assert_eq!(st.constant[10][15], q("-16"));
    }
    let st = cfbs_derivations::auv::structure::depth(&gb);
    assert_eq!(st.names.len(), 14);
    assert_eq!(st.sigma.len(), 10);
    assert_eq!((st.sigma[0].1[0][5].clone(), st.sigma[0].1[5][0].clone()), (q("1"), q("-1/3")));
    assert_eq!(st.k[..4], [q("1"), q("1"), q("1"), q("1")]);
    // a structure that breaks P S + S^T P = 0 is caught, naming where
    let mut bad = st.clone();
    bad.sigma[2].1[1][6] = q("2");
    assert!(structure_holds(&bad)
        .unwrap_err()
        .reason
        .starts_with("P S_Omega_12 + S_Omega_12^T P is not 0 at (nu_phi, nu_p)"));
    let mut bad = st.clone();
    bad.constant[6][1] = q("1");
    assert!(structure_holds(&bad)
        .unwrap_err()
        .reason
        .starts_with("P S0 + S0^T P is not 0 at (nu_phi, nu_p)"));
    let mut bad = st.clone();
    bad.constant[0][1] = q("1");
    assert!(structure_holds(&bad)
        .unwrap_err()
        .reason
        .starts_with("P S0 + S0^T P is not 0 at (nu_d, nu_phi)"));
    let mut bad = st.clone();
    bad.p[2] = q("0");
    assert_eq!(structure_holds(&bad).unwrap_err().reason, "P entry nu_theta is not positive");
    let mut bad = st;
    bad.k[3] = q("-1");
    assert_eq!(bad.matrix_at(&[0.0; 10])[3][3], 1.0);
    assert_eq!(structure_holds(&bad).unwrap_err().reason, "K entry nu_psi is negative");
}

#[test]
fn matrix_at_evaluates_the_affine_form() {
    let g = paper();
    let mut gb = g.auv.as_ref().unwrap().behaviors[1].clone();
    gb.p2[1] = q("2");
    let st = cfbs_derivations::auv::structure::depth(&gb);
    let mut sigma = vec![0.0; 10];
    sigma[0] = 0.5;
    let a = st.matrix_at(&sigma);
    assert_eq!(a[0][0], -1.0);
    assert_eq!(a[0][5], 0.5);
    assert_eq!(a[5][0], -0.25);
    assert_eq!(a[4][9], -9.0);
    assert_eq!(a[9][4], 1.0);
}

const IDS: [&str; 36] = [
    "second_order/B1/structure",
    "second_order/B1/integral-rate",
    "second_order/B1/error-rate",
    "second_order/B1/dissipation",
    "second_order/B2/structure",
    "second_order/B2/integral-rate",
    "second_order/B2/error-rate",
    "second_order/B2/dissipation",
    "second_order/switching",
    "second_order/zeno",
    "auv/B1/structure",
    "auv/B1/integral-rate/u",
    "auv/B1/integral-rate/w",
    "auv/B1/integral-rate/p",
    "auv/B1/integral-rate/q",
    "auv/B1/integral-rate/r",
    "auv/B1/error-rate",
    "auv/B1/dissipation",
    "auv/B2/structure",
    "auv/B2/integral-rate/u",
    "auv/B2/integral-rate/w",
    "auv/B2/integral-rate/p",
    "auv/B2/integral-rate/q",
    "auv/B2/integral-rate/r",
    "auv/B2/error-rate",
    "auv/B2/dissipation",
    "auv/B3/structure",
    "auv/B3/integral-rate/u",
    "auv/B3/integral-rate/w",
    "auv/B3/integral-rate/p",
    "auv/B3/integral-rate/q",
    "auv/B3/integral-rate/r",
    "auv/B3/error-rate",
    "auv/B3/dissipation",
    "auv/switching",
    "auv/zeno",
];

#[test]
fn the_gains_give_exactly_these_claims() {
    let st = derive(&paper());
    let ids: Vec<String> = st.iter().map(|s| s.id.to_string()).collect();
    assert_eq!(ids, IDS);
    for s in &st {
        assert_eq!(s.id.to_string().parse::<ClaimId>().unwrap(), s.id);
    }
    let a = |id: &str| match &st.iter().find(|s| s.id.to_string() == id).unwrap().subject {
        Subject::LinearRate { a } => a.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(a("auv/B2/integral-rate/q"), m(&[&["0", "1"], &["-1", "-5"]]));
    assert_eq!(a("auv/B1/integral-rate/u"), m(&[&["0", "1"], &["-9", "-24/5"]]));
    assert_eq!(a("auv/B3/integral-rate/r"), m(&[&["0", "1"], &["-16", "-4"]]));
    assert_eq!(a("auv/B1/integral-rate/p"), m(&[&["0", "1"], &["-1", "-24/5"]]));
    assert_eq!(a("second_order/B2/integral-rate"), m(&[&["0", "1"], &["-1/10", "-1/10"]]));
    assert_eq!(
        a("second_order/B1/error-rate"),
        m(&[&["-1", "1", "0"], &["-1", "-1", "-1/10"], &["0", "1", "0"]])
    );
    let text = |id: &str| st.iter().find(|s| s.id.to_string() == id).unwrap().text.clone();
    assert!(text("auv/B2/integral-rate/q").starts_with("the integral loop of q in B2, [[0, 1], [-Kiq, -Kq]]"));
    assert!(text("auv/B3/structure").starts_with("B3's compensated errors obey"));
    assert!(text("auv/B3/structure").contains("linear in 17 state-dependent"));
    assert!(text("auv/B1/error-rate").contains(envelope::AUV_ENVELOPE));
    // the derived objects a certificate shows
    let d = |id: &str| st.iter().find(|s| s.id.to_string() == id).unwrap().subject.to_json();
    assert_eq!(d("auv/zeno"), json!({"min_dwell": "5", "hysteresis": "1/5"}));
    assert_eq!(d("second_order/zeno"), json!({"min_dwell": "1", "hysteresis": "0"}));
    assert_eq!(
        d("second_order/switching"),
        json!({"coupling": "shared-integrator", "weights": ["1/10", "1/10"]})
    );
    assert_eq!(d("auv/switching")["coupling"], "integral-weights");
    assert_eq!(d("auv/switching")["weights"][1], json!(["9", "9", "1", "1", "16"]));
    assert_eq!(d("auv/B2/integral-rate/q"), json!({"a": [["0", "1"], ["-1", "-5"]]}));
    assert_eq!(
        d("auv/B2/error-rate")["boxes"][0],
        json!({"coefficient": "ctheta_cphi", "centre": "5/8", "radius": "3/8"})
    );
    assert_eq!(d("second_order/B2/structure")["s0"], json!([[0, 1, "-1/10"], [1, 0, "1"]]));
    assert_eq!(d("second_order/B2/structure")["k"], json!(["1/10", "0"]));
    // only the sections the gains have
    let only_so: String = paper_text()
        .split("[second_order.planner]")
        .nth(1)
        .map(|s| format!("[second_order.planner]{s}"))
        .unwrap();
    let so = derive(&cfbs_derivations::from_toml(&only_so).unwrap());
    assert_eq!(so.len(), 10);
    assert!(so.iter().all(|s| s.id.system.as_str() == builtin::SECOND_ORDER));
}

fn committed() -> certificate::Certificate {
    read(&std::fs::read(root("proofs/certificates/paper.json")).unwrap()).unwrap()
}

fn evidence_of(st: &[cfbs_kernel::statement::Statement], c: &certificate::Certificate) -> Vec<Evidence> {
    st.iter()
        .zip(&c.claims)
        .map(|(s, r)| Evidence::from_json(&s.subject, &r.evidence).unwrap())
        .collect()
}

#[test]
fn verdicts_and_texts_come_from_the_evidence() {
    let g = paper();
    let st = derive(&g);
    let c = committed();
    let ev = evidence_of(&st, &c);
    let out = evaluate(&st, &ev);
    assert!(out.iter().all(|o| o.verdict == Verdict::Proved));
    for ((s, o), r) in st.iter().zip(&out).zip(&c.claims) {
        assert_eq!(o.detail, r.detail, "{}", s.id);
        let rate = r.evidence.get("alpha").map(|a| q(a.as_str().unwrap()));
        assert_eq!(o.rate, rate, "{}", s.id);
    }
    assert_eq!(
        out[34].detail,
        "the integral-error weights p2k Kik agree exactly across the behaviors: after the reset every V_i equals the same 1/2 sum_k w_k e_k^2, and V_i' <= 0 in between"
    );
    assert!(out[35].detail.starts_with("tau_d = 5 > 0 (hysteresis 1/5)"));
    assert!(out[0]
        .detail
        .starts_with("exact: P > 0 diagonal, K >= 0, P S_j + S_j^T P = 0 for S_0 and all 0 coefficient"));
    assert!(
        out[14].detail.starts_with("alpha = 2608641/12500000 (0.208691); exact LDL^T"),
        "{}",
        out[14].detail
    );
    // evidence missing, non-positive or of the wrong kind is undecided; too fast is refuted
    let mut ev2 = ev.clone();
    ev2[14] = Evidence::None;
    ev2[16] = Evidence::None;
    if let Evidence::Rate { p, .. } = &ev[1] {
        ev2[1] = Evidence::Rate {
            alpha: q("0"),
            p: p.clone(),
        };
        ev2[2] = Evidence::Rate {
            alpha: q("10"),
            p: p.clone(),
        };
        ev2[5] = Evidence::Rate {
            alpha: q("-1"),
            p: p.clone(),
        };
    }
    if let Evidence::EnvelopeRate { aug, .. } = &ev[24] {
        ev2[24] = Evidence::EnvelopeRate {
            alpha: q("0"),
            aug: aug.clone(),
        };
        ev2[32] = Evidence::EnvelopeRate {
            alpha: q("1"),
            aug: aug.clone(),
        };
    }
    ev2[11] = ev[24].clone();
    let out2 = evaluate(&st, &ev2);
    assert_eq!(out2[14].verdict, Verdict::Undecided);
    assert_eq!(out2[14].detail, "the certificate offers no evidence for this rate");
    assert_eq!(out2[16].verdict, Verdict::Undecided);
    assert_eq!(
        (out2[1].verdict, out2[1].detail.as_str()),
        (Verdict::Undecided, "alpha is not positive")
    );
    assert_eq!(out2[5].verdict, Verdict::Undecided);
    assert_eq!(out2[24].verdict, Verdict::Undecided);
    assert_eq!(out2[2].verdict, Verdict::Refuted);
    assert!(
        out2[2].detail.starts_with("V = q^T P q does not decay at rate alpha = 10: "),
        "{}",
        out2[2].detail
    );
    assert_eq!(out2[2].rate, None);
    assert_eq!(out2[32].verdict, Verdict::Refuted);
    assert!(out2[32].detail.starts_with("V~ with eps = "), "{}", out2[32].detail);
    assert_eq!(out2[11].detail, "the evidence is not of the kind this claim takes");
    // the system claims still stand on the structures
    assert_eq!(out2[34].verdict, Verdict::Proved);
    // evaluated without the structure claims, switching has nothing to build on
    let sub = evaluate(&st[34..], &ev[34..]);
    assert_eq!(sub[0].verdict, Verdict::Undecided);
    assert_eq!(sub[1].verdict, Verdict::Undecided);
    assert_eq!(
        sub[1].detail,
        "the switching claim is not proved, so there is no dwell bound to meet"
    );
}

#[test]
fn switching_and_zeno_follow_the_gains() {
    let text = paper_text().replace("[auv.planner]", "[auv.b2]\nki = [12.0, 9.0, 1.0, 1.0, 16.0]\n\n[auv.planner]");
    let g = cfbs_derivations::from_toml(&text).unwrap();
    let st = derive(&g);
    let out = evaluate(&st, &vec![Evidence::None; st.len()]);
    assert_eq!(out[34].verdict, Verdict::Undecided);
    assert!(
        out[34]
            .detail
            .starts_with("the integral-error weights p2k Kik differ between behaviors (e_u: 9 / 12 / 9)"),
        "{}",
        out[34].detail
    );
    assert_eq!(out[35].verdict, Verdict::Undecided);
    // no planner table: the zeno claim says so
    let no_dwell = paper_text().replace(
        "[auv.planner]\nmin_dwell = 5.0      # s, as in the chapter-5 scenarios\nhysteresis = 0.2     # m, on the arrival guards\n",
        "",
    );
    assert_ne!(no_dwell, paper_text());
    let g = cfbs_derivations::from_toml(&no_dwell).unwrap();
    let st = derive(&g);
    let out = evaluate(&st, &vec![Evidence::None; st.len()]);
    assert_eq!(out[35].detail, "no [auv.planner] min_dwell in the gains");
    assert_eq!(out[34].verdict, Verdict::Proved);
    assert_eq!(out[9].verdict, Verdict::Proved);
    assert!(out[9].detail.starts_with("tau_d = 1 > 0 (hysteresis 0)"));
    assert!(out[8].detail.starts_with("one shared integrator"));
}

#[test]
fn evidence_is_read_strictly() {
    let st = derive(&paper());
    let rate = &st[14].subject;
    let env = &st[16].subject;
    let structure = &st[10].subject;
    let field = |s: &Subject, v: Value| Evidence::from_json(s, &v).unwrap_err().field;
    assert_eq!(Evidence::from_json(structure, &json!({})).unwrap(), Evidence::None);
    assert_eq!(Evidence::from_json(rate, &json!({})).unwrap(), Evidence::None);
    assert_eq!(field(structure, json!({"alpha": "1"})), "evidence.alpha");
    assert_eq!(field(rate, json!([])), "evidence");
    assert_eq!(field(rate, json!({"alpha": "1"})), "evidence.p");
    assert_eq!(
        field(rate, json!({"alpha": "1", "p": [["1", "0"], ["0", "1"]], "x": "1"})),
        "evidence.x"
    );
    assert_eq!(field(rate, json!({"alpha": 1, "p": [["1", "0"], ["0", "1"]]})), "evidence.alpha");
    assert_eq!(
        field(rate, json!({"alpha": "1/0", "p": [["1", "0"], ["0", "1"]]})),
        "evidence.alpha"
    );
    assert_eq!(field(rate, json!({"alpha": "1", "p": [["1", "0"]]})), "evidence.p");
    assert_eq!(field(rate, json!({"alpha": "1", "p": [["1", "0"], ["0"]]})), "evidence.p");
    assert_eq!(
        field(rate, json!({"alpha": "1", "p": [["1", "0"], ["0", "x"]]})),
        "evidence.p[1][1]"
    );
    let long = "1".repeat(cfbs_kernel::verify::MAX_EVIDENCE_TEXT + 1);
    assert_eq!(field(rate, json!({"alpha": long, "p": [["1", "0"], ["0", "1"]]})), "evidence.alpha");
    // one eps and one tau per integral error (five on the AUV), each a rational string
    let five = |x: &str| json!([x, x, x, x, x]);
    assert_eq!(field(env, json!({"alpha": "1", "eps": five("1")})), "evidence.tau");
    assert_eq!(
        field(env, json!({"alpha": "1", "eps": five("1"), "tau": five("z")})),
        "evidence.tau[0]"
    );
    assert_eq!(field(env, json!({"alpha": "1", "eps": "1", "tau": five("1")})), "evidence.eps");
    assert_eq!(
        field(env, json!({"alpha": "1", "eps": ["1", "1"], "tau": five("1")})),
        "evidence.eps"
    );
    assert_eq!(
        field(env, json!({"alpha": "1", "eps": ["1", "1", "1", "1", "x"], "tau": five("1")})),
        "evidence.eps[4]"
    );
    let e = Evidence::from_json(env, &json!({"alpha": "1/2", "eps": five("1/3"), "tau": five("2")})).unwrap();
    assert_eq!(e.to_json(), json!({"alpha": "1/2", "eps": five("1/3"), "tau": five("2")}));
    let r = Evidence::from_json(rate, &json!({"alpha": "1/2", "p": [["1", "0"], ["0", "2"]]})).unwrap();
    assert_eq!(r.to_json(), json!({"alpha": "1/2", "p": [["1", "0"], ["0", "2"]]}));
    assert_eq!(Evidence::None.to_json(), json!({}));
}

#[test]
fn the_reader_has_limits_and_the_report_counts() {
    let bytes = std::fs::read(root("proofs/certificates/paper.json")).unwrap();
    let mut trailing = bytes.clone();
    trailing.extend_from_slice(b" x");
    assert_eq!(read(&trailing).unwrap_err().field, "(file)");
    let big = vec![b' '; certificate::MAX_BYTES + 1];
    assert!(read(&big).unwrap_err().reason.contains("bytes"));
    let at_limit = vec![b' '; certificate::MAX_BYTES];
    assert!(
        !read(&at_limit).unwrap_err().reason.contains("bytes"),
        "exactly the limit is allowed"
    );
    for bad in [&b"{"[..], b"", b"[]", b"{\"format\": 1}"] {
        let e = read(bad).unwrap_err();
        assert_eq!(e.field, if bad.starts_with(b"{\"") { "format" } else { "(file)" }, "{e:?}");
    }
    let mut v: Value = serde_json::from_slice(&bytes).unwrap();
    let one = v["claims"][0].clone();
    v["claims"] = Value::Array(vec![one.clone(); certificate::MAX_CLAIMS + 1]);
    assert_eq!(read(&serde_json::to_vec(&v).unwrap()).unwrap_err().field, "claims");
    v["claims"] = Value::Array(vec![one; certificate::MAX_CLAIMS]);
    let many = read(&serde_json::to_vec(&v).unwrap()).unwrap();
    assert_eq!(check(&many, None).problems.len(), certificate::MAX_CLAIMS - 1 + 35);
    let c = committed();
    let r = check(&c, None);
    assert_eq!(
        (r.proved(), r.claims.len(), r.problems.len()),
        (46, 46, 0),
        "36, and two through the code per behavior"
    );
    assert!(r.passed());
    assert!(c.all_proved());
    c.assert_proved();
    assert_eq!(c.claim("auv/zeno").unwrap().kind, "zeno");
    assert!(c.claim("auv/B9/zeno").is_none());
    let mut bad = c.clone();
    bad.claims[3].verdict = Verdict::Refuted;
    assert!(!bad.all_proved());
    assert!(std::panic::catch_unwind(|| bad.assert_proved()).is_err());
    let r = check(&bad, None);
    assert_eq!(r.proved(), 46);
    assert!(!r.passed());
    assert!(r.problems[0].reason.starts_with("recorded as Refuted, the kernel finds Proved"));
    let mut unreadable = c.clone();
    unreadable.gains = json!({"auv": {"k_ne": "x"}});
    let r = check(&unreadable, None);
    assert!(r.claims.is_empty() && !r.passed());
    assert!(r.problems.iter().any(|p| p.at.starts_with("gains.auv")), "{:?}", r.problems);
    // assembling from the kernel's own derivation reproduces the committed file's records
    let g = paper();
    let st = derive(&g);
    let ev: Vec<(Evidence, Value)> = evidence_of(&st, &c).into_iter().map(|e| (e, Value::Null)).collect();
    let again = cfbs_derivations::assemble(&g, ev, &c.cfbs_version);
    for (a, b) in again.claims.iter().zip(&c.claims) {
        assert_eq!(
            (&a.id, &a.kind, &a.statement, &a.derived, &a.evidence, a.verdict, &a.detail),
            (&b.id, &b.kind, &b.statement, &b.derived, &b.evidence, b.verdict, &b.detail)
        );
    }
    assert_eq!(
        (again.format.as_str(), again.version),
        (certificate::FORMAT, certificate::FORMAT_VERSION)
    );
    assert_eq!(again.gains_sha256, c.gains_sha256);
}

#[test]
fn gains_are_read_with_every_rule() {
    let text = paper_text();
    let g = paper();
    let a = g.auv.as_ref().unwrap();
    assert_eq!(g.sha256(), "b50df40005d4b0a7e2c0c4ff831b8e8b100e1558f9c60d7328766326ca4cdf91");
    assert_eq!(a.behaviors[0], a.behaviors[2]);
    assert_eq!(a.behaviors[0].k_rate, [q("24/5"), q("5"), q("4")]);
    assert_eq!(
        a.filters.rate[2].magnitude,
        Some((-q("0.4363323129985824"), q("0.4363323129985824")))
    );
    assert_eq!(a.filters.d.rate, Some(q("3/10")));
    assert_eq!(a.filters.ne.rate, None);
    assert_eq!(a.dwell.as_ref().unwrap().hysteresis, q("1/5"));
    let so = g.second_order.as_ref().unwrap();
    assert_eq!(so.b2.k2, q("1/10"));
    assert_eq!(so.dwell.as_ref().unwrap().hysteresis, q("0"));
    // overrides apply to their behavior only, and errors name the table they came from
    let o =
        cfbs_derivations::from_toml(&text.replace("[auv.planner]", "[auv.b3]\nk_a = 2.5\nk_rate = [1, 2, 3]\n\n[auv.planner]")).unwrap();
    let oa = o.auv.unwrap();
    assert_eq!((oa.behaviors[2].k_a.clone(), oa.behaviors[0].k_a.clone()), (q("5/2"), q("1")));
    assert_eq!(oa.behaviors[2].k_rate, [q("1"), q("2"), q("3")]);
    assert_eq!(oa.behaviors[1].k_rate, a.behaviors[1].k_rate);
    let err = |t: &str| cfbs_derivations::from_toml(t).unwrap_err();
    let e = err(&text.replace("[auv.planner]", "[auv.b2]\nk_d = 0\n\n[auv.planner]"));
    assert_eq!((e.field.as_str(), e.reason.as_str()), ("auv.b2.k_d", "must be > 0, got 0"));
    for (name, arr) in [("k_ne", "0"), ("k_d", "0"), ("k_a", "0")] {
        let e = err(&text.replace("[auv.planner]", &format!("[auv.b1]\n{name} = {arr}\n\n[auv.planner]")));
        assert_eq!(e.field, format!("auv.b1.{name}"));
    }
    for (name, arr) in [
        ("k_att", "[1, 0, 1]"),
        ("k_vel", "[1, 0]"),
        ("k_rate", "[1, 0, 1]"),
        ("ki", "[1, 0, 1, 1, 1]"),
        ("p2", "[1, 0, 1, 1, 1]"),
    ] {
        let e = err(&text.replace("[auv.planner]", &format!("[auv.b3]\n{name} = {arr}\n\n[auv.planner]")));
        assert_eq!(e.field, format!("auv.b3.{name}[1]"), "{name}");
    }
    assert_eq!(err(&text.replace("k_ne = 0.2", "k_ne = -0.2")).field, "auv.k_ne");
    assert_eq!(err(&text.replace("k_vel = [4.8, 4.8]", "k_vel = [4.8, 0]")).field, "auv.k_vel[1]");
    assert_eq!(
        err(&text.replace("hysteresis = 0.2 ", "hysteresis = -0.2 ")).field,
        "auv.planner.hysteresis"
    );
    assert_eq!(
        err(&text.replace("min_dwell = 5.0 ", "min_dwell = 0 ")).field,
        "auv.planner.min_dwell"
    );
    assert_eq!(err(&text.replace("ne = { wn = 0.6,", "ne = { wn = 0,")).field, "auv.filters.ne.wn");
    assert_eq!(err(&text.replace("zeta = 0.8507 }", "zeta = 0 }")).field, "auv.filters.ne.zeta");
    assert_eq!(
        err(&text.replace(
            "d = { wn = 1.0, zeta = 0.8507, rate = 0.3 }",
            "d = { wn = 1.0, zeta = 0.8507, rate = 0 }"
        ))
        .field,
        "auv.filters.d.rate"
    );
    assert_eq!(
        err(&text.replace("limit = 0.4363323129985824", "limit = 0")).field,
        "auv.filters.rate[2].limit"
    );
    assert_eq!(
        err(&text.replace("vel = [{ wn = 12.0,", "vel = [{ wn = -12.0,")).field,
        "auv.filters.vel[0].wn"
    );
    assert_eq!(
        err(&text.replace("att = [{ wn = 6.283185307179586,", "att = [{ wn = 0,")).field,
        "auv.filters.att[0].wn"
    );
    let so_filter = |f: &str| {
        err(&text.replace(
            "x2c_filter = { wn = 1.0, zeta = 0.9 }",
            &format!("x2c_filter = {{ wn = 1.0, zeta = 0.9, {f} }}"),
        ))
    };
    assert_eq!(so_filter("min = 1").field, "second_order.b2.x2c_filter.max");
    assert_eq!(so_filter("max = 1").field, "second_order.b2.x2c_filter.min");
    let e = so_filter("min = 2, max = 1");
    assert_eq!(
        (e.field.as_str(), e.reason.as_str()),
        ("second_order.b2.x2c_filter.max", "must be above min = 2, got 1")
    );
    assert_eq!(so_filter("min = 1, max = 1").field, "second_order.b2.x2c_filter.max");
    assert_eq!(so_filter("rate = 0").field, "second_order.b2.x2c_filter.rate");
    let ok = cfbs_derivations::from_toml(&text.replace(
        "x2c_filter = { wn = 1.0, zeta = 0.9 }",
        "x2c_filter = { wn = 1.0, zeta = 0.9, min = -1, max = 1, rate = 2 }",
    ))
    .unwrap();
    let f = &ok.second_order.unwrap().b2.x2c_filter;
    assert_eq!((f.magnitude.clone(), f.rate.clone()), (Some((q("-1"), q("1"))), Some(q("2"))));
    for (k, field) in ["k1", "k2", "ki", "p2"].iter().zip([
        "second_order.b1.k1",
        "second_order.b1.k2",
        "second_order.b1.ki",
        "second_order.b1.p2",
    ]) {
        let from = text.find("[second_order.b1]").unwrap();
        let t = format!(
            "{}{}",
            &text[..from],
            text[from..].replacen(&format!("\n{k} = "), &format!("\n{k} = -"), 1)
        );
        assert_eq!(err(&t).field, field, "{k}");
    }
    for (k, field) in ["k2", "ki", "p2"]
        .iter()
        .zip(["second_order.b2.k2", "second_order.b2.ki", "second_order.b2.p2"])
    {
        let from = text.find("[second_order.b2]").unwrap();
        let t = format!(
            "{}{}",
            &text[..from],
            text[from..].replacen(&format!("\n{k} = "), &format!("\n{k} = -"), 1)
        );
        assert_eq!(err(&t).field, field, "{k}");
    }
    let from = text.find("[second_order.b1]").unwrap();
    let t = format!(
        "{}{}",
        &text[..from],
        text[from..].replacen("x1c_filter = { wn = 10.0", "x1c_filter = { wn = 0", 1)
    );
    assert_eq!(err(&t).field, "second_order.b1.x1c_filter.wn");
    let t = format!(
        "{}{}",
        &text[..from],
        text[from..].replacen("x2c_filter = { wn = 100.0", "x2c_filter = { wn = 0", 1)
    );
    assert_eq!(err(&t).field, "second_order.b1.x2c_filter.wn");
    let t = format!("{}{}", &text[..from], text[from..].replacen("zeta = 0.9 }", "zeta = 0 }", 1));
    assert_eq!(err(&t).field, "second_order.b1.x1c_filter.zeta");
    assert_eq!(err("").reason, "needs an [auv] or a [second_order] table");
    assert_eq!(err("x = 1\n").field, "x");
}

#[test]
fn gains_numbers_and_the_canonical_form() {
    assert_eq!(gains::literal("0.25").unwrap(), q("1/4"));
    assert_eq!(gains::literal(" 2e3 ").unwrap(), q("2000"));
    assert_eq!(gains::literal(&format!("0.{}", "1".repeat(62))).map(|_| ()), Ok(()));
    assert!(gains::literal(&"1".repeat(65))
        .unwrap_err()
        .expected
        .contains("at most 64 characters"));
    assert!(gains::literal("1/2").unwrap_err().expected.contains("fraction"));
    assert!(gains::literal("inf").unwrap_err().expected.contains("finite"));
    assert!(gains::literal("-NaN").unwrap_err().expected.contains("finite"));
    assert!(gains::literal("abc").unwrap_err().expected.contains("a decimal number"));
    assert!(gains::literal("1000000000").is_ok());
    assert!(gains::literal("-1000000000").is_ok());
    assert!(gains::literal("1000000000.5").unwrap_err().expected.contains("magnitude"));
    assert!(gains::literal("-1e10").unwrap_err().expected.contains("magnitude"));
    let c = |v: Value| gains::canonicalize(&v);
    assert_eq!(
        c(json!({"a": ["9.0", "2e-1", 3, "0x1"]})).map_err(|e| e.field),
        Err("a[3]".to_string())
    );
    assert_eq!(c(json!({"a": ["9.0", "2e-1", 3]})).unwrap(), json!({"a": ["9", "0.2", "3"]}));
    assert_eq!(c(json!({"a": {"b": true}})).unwrap_err().field, "a.b");
    assert_eq!(c(json!({"a": null})).unwrap_err().field, "a");
    let mut deep = json!("1");
    for _ in 0..(gains::MAX_DEPTH + 1) {
        deep = json!({ "x": deep });
    }
    assert!(c(deep).unwrap_err().reason.contains("nested"));
    let mut ok = json!("1");
    for _ in 0..gains::MAX_DEPTH {
        ok = json!({ "x": ok });
    }
    assert!(c(ok).is_ok());
    let mut arrays = json!("1");
    for _ in 0..(gains::MAX_DEPTH + 1) {
        arrays = json!([arrays]);
    }
    assert!(c(arrays).unwrap_err().reason.contains("nested"));
    // TOML integers in any radix, floats by their literal, strings and dates refused
    let g = cfbs_derivations::from_toml(&paper_text().replace("min_dwell = 1.0", "min_dwell = 0x10")).unwrap();
    assert_eq!(g.second_order.unwrap().dwell.unwrap().min_dwell, q("16"));
    let e = cfbs_derivations::from_toml(&paper_text().replace("min_dwell = 1.0", "min_dwell = 1979-05-27")).unwrap_err();
    assert_eq!(e.field, "second_order.planner.min_dwell");
    let mut deep_toml = String::from("[auv]\nx = ");
    deep_toml.push_str(&"[".repeat(gains::MAX_DEPTH + 2));
    deep_toml.push_str(&"]".repeat(gains::MAX_DEPTH + 2));
    assert!(cfbs_derivations::from_toml(&deep_toml).unwrap_err().reason.contains("nested"));
    assert_eq!(
        gains::sha256_hex(&json!({})),
        "44136fa355b3678a1146ad16f7e8649e94fb4fc21fe77e8310c060f61caaff8a"
    );
    assert_eq!(cfbs_derivations::from_canonical(&paper().canonical).unwrap(), paper());
}

#[test]
fn claim_names_are_stable() {
    let n = |s: &str| Name::new(s).unwrap();
    let ids: Vec<String> = derive(&paper()).iter().map(|s| s.id.to_string()).collect();
    for b in builtin::BEHAVIORS {
        for l in builtin::AUV_LOOPS {
            assert!(ids.contains(&format!("auv/{b}/integral-rate/{l}")));
        }
    }
    assert!(!ids.iter().any(|i| i.starts_with("second_order/B3")));
    assert_eq!(ClaimKind::ErrorRate.to_string(), "error-rate");
    assert_eq!(
        ClaimId::integral_loop(&n("auv"), &n("B3"), &n("p")).to_string(),
        "auv/B3/integral-rate/p"
    );
    assert_eq!(
        ClaimId::of(&n("second_order"), &n("B2"), ClaimKind::Structure).to_string(),
        "second_order/B2/structure"
    );
    assert_eq!(ClaimId::system_wide(&n("auv"), ClaimKind::Zeno).to_string(), "auv/zeno");
    let id: ClaimId = serde_json::from_value(json!("auv/B1/error-rate")).unwrap();
    assert_eq!(serde_json::to_value(id).unwrap(), json!("auv/B1/error-rate"));
    assert!(serde_json::from_value::<ClaimId>(json!("auv/B1/error")).is_err());
    assert!("auv/B1/integral-rate/q/r".parse::<ClaimId>().is_err());
    assert!("auv/B1".parse::<ClaimId>().is_err());
    assert!("".parse::<ClaimId>().is_err());
}

/// The bounded LMI against a re-derivation by hand on a small structure that uses every
/// branch (a diagonal spread, spreads on both sides of an integral error, a zero radius).
#[test]
fn the_bounded_lmi_is_the_documented_formula() {
    use cfbs_kernel::structure::ErrorStructure;
    let st = ErrorStructure {
        names: vec!["e_u".into(), "nu_u".into(), "nu_x".into()],
        p: vec![q("2"), q("1"), q("1")],
        k: vec![q("0"), q("3"), q("1")],
        constant: m(&[&["0", "1", "0"], &["-2", "0", "0"], &["0", "0", "0"]]),
        sigma: vec![
            ("a".into(), m(&[&["0", "0", "1"], &["0", "0", "0"], &["-2", "0", "0"]])),
            ("b".into(), m(&[&["1", "0", "0"], &["0", "0", "0"], &["0", "0", "0"]])),
            ("c".into(), m(&[&["0", "0", "0"], &["0", "0", "1"], &["0", "0", "0"]])),
        ],
    };
    let env = cfbs_kernel::envelope::Envelope {
        boxes: vec![(q("1/2"), q("1/4")), (q("0"), q("1/3")), (q("1"), q("0"))],
        statement: "test".into(),
    };
    let (eps, tau, alpha) = (q("1/10"), q("1/2"), q("1/7"));
    // by hand: P~, A(c), A^T P~ + P~ A, then each spread |n| (tau e_a e_a^T + e_b e_b^T / tau)
    // with tau on the integral error's side, plus r |n_aa| on the diagonal
    let pt = m(&[&["2", "1/10", "0"], &["1/10", "1", "0"], &["0", "0", "1"]]);
    assert_eq!(rate::augmented_p(&st, &rate::Augmentation::uniform(&st, &eps, &Q::one())), pt);
    let a = m(&[&["0", "1", "1/2"], &["-2", "-3", "1"], &["-1", "0", "-1"]]);
    let sym = |x: &QMatrix, y: &QMatrix| rational::add_scaled(&rational::mul(&rational::transpose(x), y), &rational::mul(y, x), &Q::one());
    let mut expect = sym(&a, &pt);
    for ((_, s), (_, r)) in st.sigma.iter().zip(&env.boxes) {
        let n = sym(s, &pt);
        for i in 0..3 {
            expect[i][i] += r * n[i][i].abs();
            for j in (i + 1)..3 {
                let v = r * n[i][j].abs();
                let (ti, tj) = match (st.names[i].starts_with("e_"), st.names[j].starts_with("e_")) {
                    (true, false) => (tau.clone(), Q::one() / &tau),
                    (false, true) => (Q::one() / &tau, tau.clone()),
                    _ => (Q::one(), Q::one()),
                };
                expect[i][i] += &v * ti;
                expect[j][j] += &v * tj;
            }
        }
    }
    assert_eq!(rate::robust_base(&st, &env, &rate::Augmentation::uniform(&st, &eps, &tau)), expect);
    // the numbers themselves, worked out apart from this code (so the loop above is not
    // merely the code's twin)
    assert_eq!(
        expect,
        m(&[
            &["19/20", "-3/10", "1/10"],
            &["-3/10", "-137/24", "21/20"],
            &["1/10", "21/20", "-79/40"]
        ])
    );
    let full = rate::robust_matrix(&st, &env, &rate::Augmentation::uniform(&st, &eps, &tau), &alpha);
    assert_eq!(full, rational::add_scaled(&expect, &pt, &(q("2") * &alpha)));
}

#[test]
fn limits_hold_exactly_at_their_boundaries() {
    let at = format!("1{}", "0".repeat(rational::MAX_TEXT - 1));
    assert!(rational::parse(&at).is_some());
    assert!(rational::parse(&format!("{at}0")).is_none());
    let st = derive(&paper());
    let ev = format!("1{}", "0".repeat(cfbs_kernel::verify::MAX_EVIDENCE_TEXT - 1));
    let ok = Evidence::from_json(&st[12].subject, &json!({"alpha": ev, "p": [["1", "0"], ["0", "1"]]}));
    assert!(ok.is_ok(), "{ok:?}");
    // TOML nesting: arrays down to the limit are read (then refused as unknown), one more is too deep
    let nested = |k: usize| format!("[auv]\nx = {}1{}\n", "[".repeat(k), "]".repeat(k));
    // (the root table, [auv] and x take three levels)
    let within = cfbs_derivations::from_toml(&nested(gains::MAX_DEPTH - 3)).unwrap_err();
    assert!(!within.reason.contains("nested"), "{within:?}");
    let beyond = cfbs_derivations::from_toml(&nested(gains::MAX_DEPTH - 2)).unwrap_err();
    assert!(beyond.reason.contains("nested"), "{beyond:?}");
    assert_eq!(beyond.field, format!("auv.x{}", "[0]".repeat(gains::MAX_DEPTH - 2)));
    // gains through serde's float path (a scenario's inline gains) and its messages
    let b2: cfbs_derivations::second_order::RawSoB2 =
        toml::from_str("k2 = 0.25\nki = 2\np2 = 1.5\nx2c_filter = { wn = 1, zeta = 0.5 }").unwrap();
    let b1: cfbs_derivations::second_order::RawSoB1 =
        toml::from_str("k1 = 1\nk2 = 1\nki = 0.5\np2 = 1\nx1c_filter = { wn = 1, zeta = 1 }\nx2c_filter = { wn = 2, zeta = 1 }").unwrap();
    let (g1, g2) = cfbs_derivations::second_order::read(&b1, &b2, "").unwrap();
    assert_eq!((g1.ki, g2.k2, g2.p2), (q("1/2"), q("1/4"), q("3/2")));
    let inf = toml::from_str::<cfbs_derivations::second_order::RawSoB2>("k2 = inf\nki = 2\np2 = 1\nx2c_filter = { wn = 1, zeta = 0.5 }")
        .unwrap_err();
    assert!(inf.message().contains("finite"), "{inf}");
    let e = cfbs_derivations::from_canonical(&json!({"second_order": {"b1": {"k1": ["1"]}}})).unwrap_err();
    assert!(e.reason.contains("expected a number"), "{e:?}");
    // a pivot sequence with a zero-diagonal Schur complement: the witness lives in the original coordinates
    let a = m(&[&["1", "1", "1"], &["1", "1", "2"], &["1", "2", "1"]]);
    match definiteness(&a) {
        Definiteness::Indefinite { witness, value } => {
            assert!(value.is_negative());
            assert_eq!(rational::quad(&a, &witness), value);
        }
        d => panic!("{d:?}"),
    }
}

#[test]
fn the_depth_structure_couples_attitude_and_rates_through_omega() {
    let mut gb = paper().auv.unwrap().behaviors[1].clone();
    gb.p2 = [q("2"), q("3"), q("5"), q("7"), q("11")];
    let st = cfbs_derivations::auv::structure::depth(&gb);
    assert_eq!((st.constant.len(), st.constant[0].len()), (14, 14));
    for j in 0..3 {
        for k in 0..3 {
            let s = &st.sigma[1 + 3 * j + k];
            assert_eq!(s.0, format!("Omega_{}{}", j + 1, k + 1));
            assert_eq!(s.1[1 + j][6 + k], q("1"));
            assert_eq!(s.1[6 + k][1 + j], -Q::one() / &gb.p2[2 + k]);
            let nonzero: usize = s.1.iter().map(|r| r.iter().filter(|x| !x.is_zero()).count()).sum();
            assert_eq!(nonzero, 2);
        }
    }
    let tr = cfbs_derivations::auv::structure::trajectory(&gb, false);
    assert_eq!((tr.constant.len(), tr.constant[0].len()), (16, 16));
    assert!(tr.sigma.iter().all(|(_, s)| s.len() == 16));
}

#[test]
fn the_dissipation_inequality_is_decided_exactly() {
    // x' = -x + d, V = x^2: V' = -2 x^2 + 2 x d <= -2 alpha V + gamma d^2 iff
    // [[-2 + 2 alpha, 1], [1, -gamma]] <= 0 iff (2 - 2 alpha) gamma >= 1
    let a = m(&[&["-1"]]);
    let p = m(&[&["1"]]);
    assert!(rate::verify_dissipation(&a, &p, &q("1/2"), &q("1"))
        .unwrap()
        .ends_with(">= 0 (singular)"));
    assert!(rate::verify_dissipation(&a, &p, &q("1/2"), &q("2"))
        .unwrap()
        .contains("> 0 (smallest pivot"));
    let e = rate::verify_dissipation(&a, &p, &q("1/2"), &q("99/100")).unwrap_err();
    assert!(e.reason.starts_with("the dissipation inequality fails: witness"), "{}", e.reason);
    assert!(
        rate::verify_dissipation(&a, &p, &q("1"), &q("1000")).is_err(),
        "no gamma at the full rate"
    );
    assert!(rate::verify_dissipation(&a, &p, &q("1/4"), &q("2/3")).is_ok(), "(3/2)(2/3) = 1");
    assert!(rate::verify_dissipation(&a, &p, &q("1/4"), &q("666/1000")).is_err());
    // the gain scales with P: V = 2 x^2 gives [[-4 + 4 alpha, 2], [2, -gamma]], gamma >= 2 at 1/2
    let p2 = m(&[&["2"]]);
    assert!(rate::verify_dissipation(&a, &p2, &q("1/2"), &q("2")).is_ok());
    assert!(rate::verify_dissipation(&a, &p2, &q("1/2"), &q("199/100")).is_err());
    // P must be positive definite, symmetric, the right size
    assert!(rate::verify_dissipation(&a, &m(&[&["-1"]]), &q("1/2"), &q("9"))
        .unwrap_err()
        .reason
        .starts_with("P is not positive definite"));
    assert!(rate::verify_dissipation(&a, &m(&[&["1", "0"], &["0", "1"]]), &q("1/2"), &q("9"))
        .unwrap_err()
        .reason
        .starts_with("P must be 1x1"));
    let one_row_of_two = rate::verify_dissipation(&a, &m(&[&["1", "0"]]), &q("1/2"), &q("9")).unwrap_err();
    assert!(one_row_of_two.reason.starts_with("P must be 1x1"), "{}", one_row_of_two.reason);
    let a2 = m(&[&["-1", "0"], &["0", "-1"]]);
    let e = rate::verify_dissipation(&a2, &m(&[&["1", "0"], &["1/2", "1"]]), &q("1/2"), &q("9")).unwrap_err();
    assert!(e.reason.starts_with("P is not symmetric"), "{}", e.reason);
    // two coordinates, a coupling: d enters both
    let a3 = m(&[&["-2", "1"], &["-1", "-2"]]);
    let i2 = m(&[&["1", "0"], &["0", "1"]]);
    // A^T + A = -4 I: [[-4 + 2 alpha, ., 1, 0], ...]: gamma >= 1 / (4 - 2 alpha)
    assert!(rate::verify_dissipation(&a3, &i2, &q("1"), &q("1/2")).is_ok());
    assert!(rate::verify_dissipation(&a3, &i2, &q("1"), &q("49/100")).is_err());
}

#[test]
fn a_dissipation_claim_on_the_envelope_and_its_outcomes() {
    let g = paper();
    let st = derive(&g);
    let c = committed();
    let ev = evidence_of(&st, &c);
    let at = |id: &str| st.iter().position(|s| s.id.to_string() == id).unwrap();
    let (b2, so) = (at("auv/B2/dissipation"), at("second_order/B1/dissipation"));
    assert_eq!(st[b2].id.kind, ClaimKind::Dissipation);
    let out = evaluate(&st, &ev);
    let Evidence::EnvelopeDissipation {
        alpha,
        aug,
        gamma,
        gamma_e,
    } = &ev[b2]
    else {
        panic!("{:?}", ev[b2])
    };
    assert_eq!(out[b2].verdict, Verdict::Proved);
    assert_eq!((out[b2].rate.as_ref(), out[b2].gain.as_ref()), (Some(alpha), Some(gamma)));
    assert!(
        out[b2].detail.contains(&format!("gamma = {}", rational::to_string(gamma))),
        "{}",
        out[b2].detail
    );
    let Subject::EnvelopeDissipation {
        structure,
        envelope: Ok(env),
    } = &st[b2].subject
    else {
        panic!()
    };
    assert!(rate::verify_robust_dissipation(structure, env, aug, alpha, gamma, gamma_e).is_ok());
    assert!(rate::verify_robust_dissipation(structure, env, aug, alpha, &(gamma * q("99/100")), gamma_e).is_err());
    assert!(rate::verify_robust_dissipation(structure, env, aug, alpha, gamma, &(gamma_e * q("99/100"))).is_err());
    let refused = |a: rate::Augmentation| {
        rate::verify_robust_dissipation(structure, env, &a, alpha, gamma, gamma_e)
            .unwrap_err()
            .reason
    };
    let zero_tau = rate::Augmentation {
        tau: vec![q("0"); aug.tau.len()],
        ..aug.clone()
    };
    assert!(refused(zero_tau).contains("tau"));
    let large_eps = rate::Augmentation {
        eps: vec![q("10"); aug.eps.len()],
        ..aug.clone()
    };
    assert!(refused(large_eps).starts_with("P~ is not positive definite"));
    let short = cfbs_kernel::envelope::Envelope {
        boxes: env.boxes[1..].to_vec(),
        statement: env.statement.clone(),
    };
    assert!(rate::verify_robust_dissipation(structure, &short, aug, alpha, gamma, gamma_e).is_err());
    // outcomes: too small a gain is refuted, non-positive numbers undecided, none undecided
    let mut ev2 = ev.clone();
    ev2[b2] = Evidence::EnvelopeDissipation {
        alpha: alpha.clone(),
        aug: aug.clone(),
        gamma: gamma * q("1/2"),
        gamma_e: gamma_e.clone(),
    };
    let Evidence::Dissipation { alpha: sa, gamma: sg, p } = &ev[so] else {
        panic!()
    };
    ev2[so] = Evidence::Dissipation {
        alpha: sa.clone(),
        gamma: q("0"),
        p: p.clone(),
    };
    let so2 = at("second_order/B2/dissipation");
    ev2[so2] = Evidence::Dissipation {
        alpha: q("-1"),
        gamma: sg.clone(),
        p: p.clone(),
    };
    let b1 = at("auv/B1/dissipation");
    ev2[b1] = Evidence::None;
    let b3 = at("auv/B3/dissipation");
    ev2[b3] = ev[at("auv/B3/error-rate")].clone();
    let out2 = evaluate(&st, &ev2);
    assert_eq!(out2[b2].verdict, Verdict::Refuted);
    assert!(
        out2[b2]
            .detail
            .starts_with("V' <= -2 alpha V + gamma |d|^2 does not hold with alpha = "),
        "{}",
        out2[b2].detail
    );
    assert_eq!((out2[b2].rate.as_ref(), out2[b2].gain.as_ref()), (None, None));
    assert_eq!(
        (out2[so].verdict, out2[so].detail.as_str()),
        (Verdict::Undecided, "gamma is not positive")
    );
    assert_eq!(
        (out2[so2].verdict, out2[so2].detail.as_str()),
        (Verdict::Undecided, "alpha is not positive")
    );
    assert_eq!(
        out2[b1].detail,
        "the certificate offers no evidence for this dissipation inequality"
    );
    assert_eq!(out2[b3].detail, "the evidence is not of the kind this claim takes");
    // the second-order claim on a fixed matrix: the committed gain, and just below it
    let Subject::LinearDissipation { a } = &st[so].subject else {
        panic!()
    };
    assert!(rate::verify_dissipation(a, p, sa, sg).is_ok());
    assert_eq!(out[so].gain.as_ref(), Some(sg));
    // the derived objects say where d enters
    assert_eq!(st[so].subject.to_json()["input"], json!(cfbs_kernel::statement::DISTURBANCE_INPUT));
    assert_eq!(st[b2].subject.to_json()["input"], json!(cfbs_kernel::statement::DISTURBANCE_INPUT));
    assert_eq!(st[b2].subject.to_json()["boxes"].as_array().unwrap().len(), 10);
}

#[test]
fn dissipation_evidence_is_read_strictly() {
    let st = derive(&paper());
    let at = |id: &str| &st.iter().find(|s| s.id.to_string() == id).unwrap().subject;
    let (lin, env) = (at("second_order/B2/dissipation"), at("auv/B2/dissipation"));
    let field = |s: &Subject, v: Value| Evidence::from_json(s, &v).unwrap_err().field;
    let p = json!([["1", "0"], ["0", "1"]]);
    assert_eq!(field(lin, json!({"alpha": "1", "p": p})), "evidence.gamma");
    assert_eq!(field(lin, json!({"alpha": "1", "gamma": "2"})), "evidence.p");
    assert_eq!(field(lin, json!({"alpha": "1", "gamma": "x", "p": p})), "evidence.gamma");
    assert_eq!(field(lin, json!({"alpha": "1", "gamma": "2", "p": [["1"]]})), "evidence.p");
    assert_eq!(field(lin, json!({"alpha": "1", "gamma": "2", "p": p, "eps": "1"})), "evidence.eps");
    let five = |x: &str| json!([x, x, x, x, x]);
    assert_eq!(
        field(
            env,
            json!({"alpha": "1", "eps": five("1"), "tau": five("1"), "gamma_integral": "1"})
        ),
        "evidence.gamma"
    );
    assert_eq!(
        field(env, json!({"alpha": "1", "eps": five("1"), "tau": five("1"), "gamma": "1"})),
        "evidence.gamma_integral"
    );
    assert_eq!(
        field(
            env,
            json!({"alpha": "1", "eps": five("1"), "tau": five("1"), "gamma": "1", "gamma_integral": "1", "p": p})
        ),
        "evidence.p"
    );
    let full = json!({"alpha": "1/2", "eps": five("1/3"), "tau": five("2"), "gamma": "7", "gamma_integral": "9"});
    assert_eq!(Evidence::from_json(env, &full).unwrap().to_json(), full);
    let e = Evidence::from_json(lin, &json!({"alpha": "1/2", "gamma": "7", "p": p})).unwrap();
    assert_eq!(e.to_json(), json!({"alpha": "1/2", "gamma": "7", "p": p}));
    assert_eq!(Evidence::from_json(lin, &json!({})).unwrap(), Evidence::None);
}

#[test]
fn an_envelope_claim_needs_a_skew_spread() {
    // B2's structure with one coefficient matrix made one-sided: the box bound covers only
    // the eps-part of a skew spread, so the rate and dissipation checks must refuse it
    let g = paper();
    let st = cfbs_derivations::auv::structure::depth(&g.auv.as_ref().unwrap().behaviors[1]);
    let env = envelope::sixty(&st).unwrap();
    let c = committed();
    let ev = evidence_of(&derive(&g), &c);
    let statements = derive(&g);
    let at = |id: &str| statements.iter().position(|s| s.id.to_string() == id).unwrap();
    let Evidence::EnvelopeRate { alpha, aug } = &ev[at("auv/B2/error-rate")] else {
        panic!()
    };
    let Evidence::EnvelopeDissipation {
        alpha: da,
        aug: daug,
        gamma,
        gamma_e,
    } = &ev[at("auv/B2/dissipation")]
    else {
        panic!()
    };
    assert!(rate::verify_robust(&st, &env, aug, alpha).is_ok());
    let mut odd = st.clone();
    // ctheta_cphi: nu_d' += c nu_w, but nu_w' no longer -= c nu_d / p2w
    odd.sigma[0].1[5][0] = q("0");
    let e = rate::verify_robust(&odd, &env, aug, alpha).unwrap_err();
    assert!(
        e.reason.starts_with("P S_ctheta_cphi + S_ctheta_cphi^T P is not 0 at (nu_d, nu_w)"),
        "{}",
        e.reason
    );
    let e = rate::verify_robust_dissipation(&odd, &env, daug, da, gamma, gamma_e).unwrap_err();
    assert!(e.reason.contains("the box bound does not cover this coefficient"), "{}", e.reason);
    // with a zero radius the coefficient is fixed at its centre, inside A(c): no premise
    let mut fixed = env.clone();
    fixed.boxes[0].1 = q("0");
    assert!(!rate::verify_robust(&odd, &fixed, aug, alpha).is_err_and(|e| e.reason.contains("is not 0 at")));
}

#[test]
fn a_failed_premise_is_undecided_not_refuted() {
    // tau <= 0 has no counter-witness: the claim is undecided, with the premise named
    let g = paper();
    let st = derive(&g);
    let mut ev = evidence_of(&st, &committed());
    let at = |id: &str| st.iter().position(|s| s.id.to_string() == id).unwrap();
    let (rate_i, diss_i) = (at("auv/B2/error-rate"), at("auv/B2/dissipation"));
    // one loop's tau: the premise names its integral error
    if let Evidence::EnvelopeRate { aug, .. } = &mut ev[rate_i] {
        aug.tau[2] = q("0");
    }
    if let Evidence::EnvelopeDissipation { aug, .. } = &mut ev[diss_i] {
        aug.tau[2] = q("-1");
    }
    let out = evaluate(&st, &ev);
    for i in [rate_i, diss_i] {
        assert_eq!(
            (out[i].verdict, out[i].detail.as_str()),
            (Verdict::Undecided, "tau must be positive (e_p is not)"),
            "{}",
            st[i].id
        );
    }
}
