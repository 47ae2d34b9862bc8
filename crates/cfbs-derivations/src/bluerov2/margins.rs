//! The BlueROV2's saturation margins (proofs/bluerov2.md, "Saturation margins"): on each
//! behavior's level set `V <= c`, every thrust the controller asks, `f = B^+ tau` with
//! `tau` of (R10), is bounded exactly and held to what its thruster delivers (R16).
//!
//! Over the set, with `nu = nu_c + z2`:
//! - `|nu_c'_k| <= rate_k` and `|nu_c_k| <= limit_k + rate_k / (2 zeta_k wn_k)` (the
//!   velocity filters: the rate state is a lag of a value within `+-rate`, and past the
//!   magnitude limit it decays at `2 zeta wn` at least, so the command overshoots by at
//!   most `rate / (2 zeta wn)`);
//! - `|z2_k| <= sqrt(2 c / p2_k)` (from `V <= c`), so `|nu_k| <= vmax_k`;
//! - the rotation's third row `(R_31, R_32, R_33)` in the envelope's boxes.
//!
//! Thrust `i` is `sum_j B+_ij tau_j`, split as the kernel's claim reads it
//! ([`cfbs_kernel::margin`]):
//! - fixed: `M nu_c'` (each term within `+-|B+_ij M_j| rate_j`), the Coriolis terms
//!   (bilinear in `nu`, each product within `+-|coefficient| vmax_a vmax_b`), the drag (odd
//!   and increasing in each `nu_j`: within `+-|B+_ij| (Dl_j vmax_j + Dq_j vmax_j^2)`) and
//!   `g(eta)` (linear in the rotation's third row, bounded on its box);
//! - linear in the errors: `M (-K2 z2 - Ki e - P2^-1 J^T nub)`, whose `l^T P^-1 l` is
//!   `|J w|^2 + sum_j (B+_ij M_j)^2 (K2_j^2 + Ki_j) / p2_j` with `w_j = B+_ij M_j / p2_j`;
//!   `|R w_lin| = |w_lin|` (a rotation), and `|T w_ang|` is bounded by the `T` boxes.
//!
//! Every bound is rounded outward to a multiple of [`GRID`] so that the certificate's
//! numbers stay short.

use super::vehicle::ExactVehicle;
use cfbs_kernel::claim::Name;
use cfbs_kernel::gains::Filter;
use cfbs_kernel::margin::{ActuatorCommand, BehaviorMargins};
use cfbs_kernel::rational::Q;
use cfbs_kernel::FieldError;
use num_bigint::BigInt;
use num_traits::{Signed, Zero};

/// The outward rounding of every bound: `10^-6`.
pub const GRID: i64 = 1_000_000;

fn q(n: i64, d: i64) -> Q {
    Q::new(n.into(), d.into())
}

fn up(x: &Q) -> Q {
    Q::new((x * Q::from_integer(GRID.into())).ceil().to_integer(), GRID.into())
}

fn down(x: &Q) -> Q {
    Q::new((x * Q::from_integer(GRID.into())).floor().to_integer(), GRID.into())
}

/// The least multiple of [`GRID`] whose square is at least `x >= 0`.
fn sqrt_up(x: &Q) -> Q {
    let grid = BigInt::from(GRID);
    // floor(sqrt(x grid^2)) in integers, then one step up unless exact
    let scaled = (x * Q::from_integer(&grid * &grid)).ceil().to_integer();
    let mut n = scaled.sqrt();
    if &n * &n < scaled {
        n += 1;
    }
    Q::new(n, grid)
}

fn abs(x: &Q) -> Q {
    x.abs()
}

/// The set the claims are about, in words (then the envelope's).
pub const SET: &str = "every velocity command filter within its limits (|nu_c'| <= rate, |nu_c| <= limit + rate/(2 zeta wn)), the controller's model the gains' vehicle, and the attitude in the envelope";

/// Each envelope coefficient's `(centre, radius)`, by name.
pub type BoxOf<'a> = &'a dyn Fn(&str) -> (Q, Q);

/// One behavior's velocity-loop gains and weights (order u, v, w, p, q, r).
pub struct Loops<'a> {
    /// The behavior's name.
    pub behavior: &'a str,
    /// `K2`.
    pub k2: &'a [Q; 6],
    /// `Ki`.
    pub ki: &'a [Q; 6],
    /// `p2`.
    pub p2: &'a [Q; 6],
}

/// Each behavior's margins at `level` for the vehicle `v`, its velocity filters `velocity`
/// and the envelope (`envelope` in words, `box_of` each coefficient's `(centre, radius)`);
/// `field` is the saturation table's (an error names the velocity filter that does not
/// bound its command, or an allocation without rank 6).
pub fn margins(
    behaviors: &[Loops<'_>],
    velocity: &[Filter; 6],
    v: &ExactVehicle,
    level: &Q,
    (envelope, box_of): (&str, BoxOf<'_>),
    field: &str,
) -> Result<Vec<BehaviorMargins>, FieldError> {
    let bp = v
        .pseudo_inverse()
        .ok_or_else(|| FieldError::new(format!("{field}.vehicle.thrusters"), "the allocation B has not rank 6"))?;
    let mut bounds = Vec::with_capacity(6);
    for (k, f) in velocity.iter().enumerate() {
        match (&f.magnitude, &f.rate) {
            (Some((_, limit)), Some(rate)) => bounds.push((limit + rate / (q(2, 1) * &f.zeta * &f.wn), rate.clone())),
            _ => {
                return Err(FieldError::new(
                    format!("bluerov2.filters.velocity[{k}]"),
                    "a saturation margin needs its limit and rate (they bound the commands)",
                ))
            }
        }
    }
    Ok(behaviors
        .iter()
        .map(|b| {
            let vmax: Vec<Q> = (0..6)
                .map(|k| up(&(&bounds[k].0 + sqrt_up(&(q(2, 1) * level / &b.p2[k])))))
                .collect();
            let actuators = bp
                .iter()
                .enumerate()
                .map(|(i, row)| {
                    let sym = fixed_part(v, row, &vmax, &bounds);
                    let (lo, hi) = restoring(v, row, box_of);
                    ActuatorCommand {
                        name: format!("T{}", i + 1),
                        limits: v.limits.clone(),
                        fixed: (down(&(lo - &sym)), up(&(hi + sym))),
                        gain: up(&error_gain(v, row, b, box_of)),
                    }
                })
                .collect();
            BehaviorMargins {
                behavior: Name::new(b.behavior).expect("a name"),
                level: level.clone(),
                set: format!("{SET} {envelope}"),
                actuators,
            }
        })
        .collect())
}

/// The symmetric bound of the fixed part without `g(eta)`: `M nu_c'`, Coriolis, drag.
fn fixed_part(v: &ExactVehicle, row: &[Q], vmax: &[Q], bounds: &[(Q, Q)]) -> Q {
    let m = &v.mass;
    let feedforward: Q = (0..6).map(|j| abs(&(&row[j] * &m[j])) * &bounds[j].1).sum();
    // Coriolis: [w x (M1 v); v x (M1 v) + w x (M2 w)], each a sum of products nu_a nu_b
    let mut bilinear = vec![vec![Q::zero(); 6]; 6];
    let mut add_cross = |out: usize, a: [usize; 3], b: [usize; 3]| {
        // (x cross (M y))_k over the index triples a (x) and b (y)
        for k in 0..3 {
            let (s, t) = ((k + 1) % 3, (k + 2) % 3);
            let c = &row[out + k];
            bilinear[a[s]][b[t]] += c * &m[b[t]];
            bilinear[a[t]][b[s]] -= c * &m[b[s]];
        }
    };
    add_cross(0, [3, 4, 5], [0, 1, 2]);
    add_cross(3, [0, 1, 2], [0, 1, 2]);
    add_cross(3, [3, 4, 5], [3, 4, 5]);
    let mut coriolis = Q::zero();
    for a in 0..6 {
        for b in 0..6 {
            let c = if a < b {
                &bilinear[a][b] + &bilinear[b][a]
            } else if a == b {
                bilinear[a][a].clone()
            } else {
                continue;
            };
            coriolis += abs(&c) * &vmax[a] * &vmax[b];
        }
    }
    let drag: Q = (0..6)
        .map(|j| abs(&row[j]) * (&v.drag.0[j] * &vmax[j] + &v.drag.1[j] * &vmax[j] * &vmax[j]))
        .sum();
    feedforward + coriolis + drag
}

/// The range of `sum_j B+_ij g_j(eta)` on the boxes of `(R_31, R_32, R_33)`:
/// `g = [-(W-B) k; r_b B x k]` with `k` the rotation's third row.
fn restoring(v: &ExactVehicle, row: &[Q], box_of: BoxOf<'_>) -> (Q, Q) {
    let rb = &v.buoyancy_moment;
    // the coefficient of each k_m in sum_j row_j g_j
    let coefficient = |m: usize| {
        let (s, t) = ((m + 1) % 3, (m + 2) % 3);
        // (rb x k)_s has +rb_t k_m; (rb x k)_t has -rb_s k_m
        -&v.net_weight * &row[m] + &row[3 + s] * &rb[t] - &row[3 + t] * &rb[s]
    };
    let (mut lo, mut hi) = (Q::zero(), Q::zero());
    for (m, name) in ["R_31", "R_32", "R_33"].iter().enumerate() {
        let (centre, radius) = box_of(name);
        let c = coefficient(m);
        lo += &c * &centre - abs(&c) * &radius;
        hi += &c * &centre + abs(&c) * &radius;
    }
    (lo, hi)
}

/// A bound on `l^T P^-1 l` of thrust `row`'s part linear in the errors.
fn error_gain(v: &ExactVehicle, row: &[Q], b: &Loops<'_>, box_of: BoxOf<'_>) -> Q {
    let bm: Vec<Q> = (0..6).map(|j| &row[j] * &v.mass[j]).collect();
    let w: Vec<Q> = (0..6).map(|j| &bm[j] / &b.p2[j]).collect();
    let lin: Q = (0..3).map(|j| &w[j] * &w[j]).sum();
    // |T w_ang|: T = [[1, T12, T13], [0, T22, T23], [0, T32, T33]], each entry by its box
    let most = |name: &str| {
        let (c, r) = box_of(name);
        abs(&c) + r
    };
    let (w3, w4, w5) = (abs(&w[3]), abs(&w[4]), abs(&w[5]));
    let rows = [
        &w3 + most("T_12") * &w4 + most("T_13") * &w5,
        most("T_22") * &w4 + most("T_23") * &w5,
        most("T_32") * &w4 + most("T_33") * &w5,
    ];
    let ang: Q = rows.iter().map(|x| x * x).sum();
    let loops: Q = (0..6).map(|j| &bm[j] * &bm[j] * (&b.k2[j] * &b.k2[j] + &b.ki[j]) / &b.p2[j]).sum();
    lin + ang + loops
}

/// `x >= 0` (a level).
pub fn level(field: &str, x: &Q) -> Result<Q, FieldError> {
    if x.is_negative() {
        return Err(FieldError::new(format!("{field}.level"), "must be >= 0"));
    }
    Ok(x.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_up_is_the_least_grid_point_at_or_above_the_root() {
        for x in [q(0, 1), q(1, 1000), q(2, 1), q(1, 4), q(123_456_789, 7)] {
            let r = sqrt_up(&x);
            let below = &r - q(1, GRID);
            assert!(&r * &r >= x && (below.is_negative() || &below * &below < x), "{x}");
        }
    }

    #[test]
    fn the_outward_rounding_never_rounds_in() {
        for x in [q(1, 3), q(-1, 3), q(7, 1), q(-22, 7)] {
            assert!(up(&x) >= x && down(&x) <= x && &up(&x) - &x < q(1, GRID) && &x - &down(&x) < q(1, GRID));
        }
    }
}
