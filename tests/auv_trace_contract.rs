//! The trace contract: `trace.csv` has the documented columns, at every 10 ms step, and its
//! plant is the documented plant: integrating the dissertation's (3.1), (3.2), (3.13)-(3.18)
//! (written again here, independently of `src/`) from a logged state with the logged
//! thrusts reproduces the next logged state.
#![allow(clippy::disallowed_methods)] // (the platform's functions are a reference or a test input here)

use cfbs::load_scenario;
use cfbs::run_scenario;
use std::collections::HashMap;
use std::path::Path;

/// Table 3.1 (Xv, Xvv as in scenarios/vehicles/cetus2.toml).
const M: f64 = 117.02;
const W: f64 = 1156.0;
const B: f64 = 1152.4437;
const XUU: f64 = 105.16;
const XV: f64 = 190.0950;
const XVV: f64 = 165.2648;
const ZW: f64 = 190.0950;
const ZWW: f64 = 165.2648;
const XB: f64 = 0.0073;
const ZB: f64 = -0.0062;
const IX: f64 = 3.37;
const KP: f64 = 0.6598;
const IY: f64 = 45.4984;
const MQ: f64 = 7.3250;
const IZ: f64 = 30.7391;
const NR: f64 = 0.9525;
const NRR: f64 = 0.0020;
const LRX: f64 = 0.39;
const LRY: f64 = 0.15;
const LFX: f64 = 0.565;
const LBY: f64 = 0.17;

/// The plant: (3.1), (3.2), (3.13)-(3.18) with the thruster map; `roll_sign`
/// -1 gives the printed (3.12) roll row instead of (3.15)'s (the mutant).
fn plant(x: &[f64; 12], t: &[f64; 5], roll_sign: f64) -> [f64; 12] {
    let [_, _, _, ph, th, ps, u, v, w, p, q, r] = *x;
    let (s, c) = (f64::sin, f64::cos);
    let fu = t[0] + t[2];
    let fw = t[1] + t[3] + t[4];
    let tp = roll_sign * LRY * (t[1] - t[3]);
    let tq = LFX * t[4] - LRX * (t[1] + t[3]);
    let tr = LBY * (t[0] - t[2]);
    [
        c(th) * c(ps) * u + (c(ps) * s(th) * s(ph) - c(ph) * s(ps)) * v + (c(ph) * c(ps) * s(th) + s(ph) * s(ps)) * w,
        c(th) * s(ps) * u + (c(ph) * c(ps) + s(th) * s(ph) * s(ps)) * v + (-c(ps) * s(ph) + c(ph) * s(th) * s(ps)) * w,
        -s(th) * u + c(th) * s(ph) * v + c(th) * c(ph) * w,
        p + s(ph) * th.tan() * q + c(ph) * th.tan() * r,
        c(ph) * q - s(ph) * r,
        s(ph) / c(th) * q + c(ph) / c(th) * r,
        (-XUU * u * u.abs() - (W - B) * s(th) + fu) / M,
        (-XV * v - XVV * v * v.abs() + (W - B) * c(th) * s(ph)) / M,
        (-ZW * w - ZWW * w * w.abs() + (W - B) * c(th) * c(ph) + fw) / M,
        (-KP * p + ZB * B * c(th) * s(ph) + tp) / IX,
        (-MQ * q + ZB * B * s(th) + XB * B * c(th) * c(ph) + tq) / IY,
        (-NR * r - NRR * r * r.abs() - XB * B * c(th) * s(ph) + tr) / IZ,
    ]
}

#[test]
fn the_logged_plant_is_the_documented_plant() {
    let dir = std::env::temp_dir().join(format!("cfbs-contract-{}", std::process::id()));
    let scn = load_scenario(Path::new("scenarios/auv_attitude_legs.toml")).unwrap();
    run_scenario(&scn, "auv_attitude_legs.toml", &[], Some(&dir)).unwrap();
    let mut rdr = csv::Reader::from_path(dir.join("trace.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let required = [
        "t", "behavior", "n", "e", "d", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "T0", "T1", "T2", "T3", "T4",
    ];
    for c in required {
        assert!(header.iter().any(|h| h == c), "trace.csv lacks {c}");
    }
    let col: HashMap<&str, usize> = required.iter().map(|c| (*c, header.iter().position(|h| h == c).unwrap())).collect();
    let rows: Vec<Vec<f64>> = rdr
        .records()
        .map(|r| r.unwrap().iter().map(|x| x.parse::<f64>().unwrap_or(f64::NAN)).collect())
        .collect();
    let state = |r: &Vec<f64>| -> [f64; 12] { std::array::from_fn(|i| r[col[required[2 + i]]]) };
    let thrust = |r: &Vec<f64>| -> [f64; 5] { std::array::from_fn(|i| r[col[required[14 + i]]]) };
    // The thrust is logged every 10 ms; inside a step it moves with the controller (and has
    // kinks where a command filter's limit engages), so the test interpolates it
    // (quadratically through three equally spaced rows, linearly before a switch) and holds
    // the one-step difference to 1e-4. The printed (3.12) roll row misses by far more.
    let one_step = |roll_sign: f64| -> (usize, f64) {
        let (mut checked, mut worst) = (0, 0.0f64);
        for w in rows.windows(3) {
            let h = w[1][col["t"]] - w[0][col["t"]];
            let h2 = w[2][col["t"]] - w[1][col["t"]];
            if h <= 0.0 {
                continue; // the two rows of a switch
            }
            assert!(h <= 0.01 + 1e-9, "output period {h} > 10 ms");
            let (x0, t0, t1, t2) = (state(&w[0]), thrust(&w[0]), thrust(&w[1]), thrust(&w[2]));
            let quadratic = (h2 - h).abs() < 1e-9;
            let th = |a: f64| -> [f64; 5] {
                std::array::from_fn(|i| {
                    if quadratic {
                        t0[i] * (a - 1.0) * (a - 2.0) / 2.0 - t1[i] * a * (a - 2.0) + t2[i] * a * (a - 1.0) / 2.0
                    } else {
                        t0[i] + a * (t1[i] - t0[i])
                    }
                })
            };
            let add = |x: &[f64; 12], k: &[f64; 12], s: f64| -> [f64; 12] { std::array::from_fn(|i| x[i] + s * k[i]) };
            let k1 = plant(&x0, &th(0.0), roll_sign);
            let k2 = plant(&add(&x0, &k1, h / 2.0), &th(0.5), roll_sign);
            let k3 = plant(&add(&x0, &k2, h / 2.0), &th(0.5), roll_sign);
            let k4 = plant(&add(&x0, &k3, h), &th(1.0), roll_sign);
            let x1: [f64; 12] = std::array::from_fn(|i| x0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
            let logged = state(&w[1]);
            worst = worst.max((0..12).map(|i| (x1[i] - logged[i]).abs()).fold(0.0, f64::max));
            checked += 1;
        }
        (checked, worst)
    };
    let (checked, worst) = one_step(1.0);
    assert!(checked > 20_000, "only {checked} steps");
    assert!(worst < 1e-4, "largest one-step difference {worst:e}");
    let (_, mutant) = one_step(-1.0);
    assert!(mutant > 1e-3, "the printed roll row is not told apart: {mutant:e}");
    eprintln!("one-step difference: documented plant {worst:e}, printed (3.12) roll row {mutant:e}");
    let _ = std::fs::remove_dir_all(&dir);
}
