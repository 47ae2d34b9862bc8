//! The BlueROV2's vehicle file read exactly (every number the rational its text denotes),
//! for the claims that need the vehicle's model: its mass, drag and restoring forces, its
//! thrusters' allocation `B` (proofs/bluerov2.md, R2) and pseudo-inverse `B^+` (R11), and
//! what each thruster delivers (R16).

use cfbs_kernel::gains::Num;
use cfbs_kernel::rational::{self, Q};
use cfbs_kernel::FieldError;
use num_traits::{Signed, Zero};
use serde::Deserialize;
use serde_json::Value;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawThruster {
    position: [Num; 3],
    direction: [Num; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPropulsion {
    forward: Num,
    reverse: Num,
    time_constant: Num,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    mass: Num,
    volume: Num,
    density: Num,
    gravity: Num,
    inertia: [Num; 3],
    buoyancy_centre: [Num; 3],
    added_mass: [Num; 6],
    linear_drag: [Num; 6],
    quadratic_drag: [Num; 6],
    thrusters: [RawThruster; 8],
    #[serde(default)]
    thrust_limit: Option<Num>,
    #[serde(default)]
    propulsion: Option<RawPropulsion>,
}

/// The controller's model of the vehicle, exact.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactVehicle {
    /// The diagonal of `M = M_RB + M_A`.
    pub mass: [Q; 6],
    /// Linear and quadratic drag, per axis.
    pub drag: ([Q; 6], [Q; 6]),
    /// `W - B` (N).
    pub net_weight: Q,
    /// `r_b B` (N m per unit of the rotation's third row).
    pub buoyancy_moment: [Q; 3],
    /// `B` (6 x 8): column `i` is `[d_i; r_i x d_i]`.
    pub allocation: Vec<Vec<Q>>,
    /// What each thruster delivers along its direction: `(-reverse, forward)`.
    pub limits: (Q, Q),
}

fn three(x: &[Num; 3]) -> [Q; 3] {
    x.each_ref().map(|n| n.0.clone())
}

fn six(x: &[Num; 6]) -> [Q; 6] {
    x.each_ref().map(|n| n.0.clone())
}

fn cross(a: &[Q; 3], b: &[Q; 3]) -> [Q; 3] {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

impl ExactVehicle {
    /// Reads a vehicle file's tables (canonical form) at `field`.
    pub fn read(field: &str, v: &Value) -> Result<Self, FieldError> {
        let raw: RawVehicle = crate::table::read(field, v)?;
        let positive = |name: &str, x: &Num| cfbs_kernel::gains::positive(&format!("{field}.{name}"), x);
        // as the simulator's reader does: inertia > 0, added mass >= 0 (a magnitude)
        let m = positive("mass", &raw.mass)?;
        let inertia: Vec<Q> = (0..3)
            .map(|k| positive(&format!("inertia[{k}]"), &raw.inertia[k]))
            .collect::<Result<_, _>>()?;
        let am = six(&raw.added_mass);
        if let Some(k) = am.iter().position(Signed::is_negative) {
            return Err(FieldError::new(format!("{field}.added_mass[{k}]"), "must be >= 0"));
        }
        let mass = [
            &m + &am[0],
            &m + &am[1],
            &m + &am[2],
            &inertia[0] + &am[3],
            &inertia[1] + &am[4],
            &inertia[2] + &am[5],
        ];
        let drag = (six(&raw.linear_drag), six(&raw.quadratic_drag));
        for (name, d) in [("linear_drag", &drag.0), ("quadratic_drag", &drag.1)] {
            if let Some(k) = d.iter().position(Signed::is_negative) {
                return Err(FieldError::new(format!("{field}.{name}[{k}]"), "must be >= 0"));
            }
        }
        let g = positive("gravity", &raw.gravity)?;
        let buoyancy = positive("density", &raw.density)? * &g * positive("volume", &raw.volume)?;
        let net_weight = &m * &g - &buoyancy;
        let buoyancy_moment = three(&raw.buoyancy_centre).map(|x| x * &buoyancy);
        let mut allocation = vec![vec![Q::zero(); 8]; 6];
        for (i, t) in raw.thrusters.iter().enumerate() {
            let (r, d) = (three(&t.position), three(&t.direction));
            let moment = cross(&r, &d);
            for k in 0..3 {
                allocation[k][i] = d[k].clone();
                allocation[3 + k][i] = moment[k].clone();
            }
        }
        let limits = match (&raw.thrust_limit, &raw.propulsion) {
            (Some(l), None) => {
                let l = positive("thrust_limit", l)?;
                (-l.clone(), l)
            }
            (None, Some(p)) => {
                if p.time_constant.0.is_negative() {
                    return Err(FieldError::new(format!("{field}.propulsion.time_constant"), "must be >= 0"));
                }
                (
                    -positive("propulsion.reverse", &p.reverse)?,
                    positive("propulsion.forward", &p.forward)?,
                )
            }
            _ => {
                return Err(FieldError::new(
                    format!("{field}.propulsion"),
                    "give either thrust_limit or [propulsion]",
                ))
            }
        };
        Ok(Self {
            mass,
            drag,
            net_weight,
            buoyancy_moment,
            allocation,
            limits,
        })
    }

    /// `B^+ = B^T (B B^T)^-1` (8 x 6), or `None` when `B` has not rank 6.
    pub fn pseudo_inverse(&self) -> Option<Vec<Vec<Q>>> {
        pseudo_inverse(&self.allocation)
    }
}

/// `B^+ = B^T (B B^T)^-1` of a 6 x 8 allocation (8 x 6), or `None` when it has not rank 6.
pub fn pseudo_inverse(b: &[Vec<Q>]) -> Option<Vec<Vec<Q>>> {
    let gram: Vec<Vec<Q>> = (0..6)
        .map(|i| (0..6).map(|k| (0..8).map(|j| &b[i][j] * &b[k][j]).sum()).collect())
        .collect();
    // (B B^T)^-1 column by column, then B^T times it
    let columns: Vec<Vec<Q>> = (0..6)
        .map(|c| {
            rational::solve(
                gram.clone(),
                (0..6).map(|r| if r == c { Q::from_integer(1.into()) } else { Q::zero() }).collect(),
            )
        })
        .collect::<Option<_>>()?;
    Some(
        (0..8)
            .map(|j| (0..6).map(|c| (0..6).map(|i| &b[i][j] * &columns[c][i]).sum()).collect())
            .collect(),
    )
}
