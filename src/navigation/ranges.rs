//! The range sensors B3 follows a surface with (sec. 3.3.1, 4.5): three altimeters on top
//! of the vehicle, looking up at a hull, and the DVL's four beams, looking down at the
//! bottom. Each range is sampled at its sensor's rate and held in the navigation block; a
//! beam without a return holds [`NO_RETURN`]. [`surface_patch`] fits the plane through the
//! points they hit: the surface's depth over the vehicle and its slope, all B3 needs.

use super::dvl::Dvl;
use crate::scenario::{finite, FieldError};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

/// What a range without a return holds.
pub const NO_RETURN: f64 = -1.0;

/// `[navigation.altimeters]`: three upward-looking altimeters.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Altimeters {
    /// Sample rate (Hz).
    pub rate: f64,
    /// Range noise (m).
    pub sigma: f64,
    /// Largest range (m).
    pub max_range: f64,
    /// Mounting points in the body frame (m); each looks along the body's up axis.
    #[serde(deserialize_with = "crate::scenario::exact::matrix")]
    pub mounts: [[f64; 3]; 3],
}

impl Default for Altimeters {
    /// Forward on the centreline, and aft to port and to starboard.
    fn default() -> Self {
        Altimeters {
            rate: 10.0,
            sigma: 0.01,
            max_range: 30.0,
            mounts: [[0.5, 0.0, -0.2], [-0.4, -0.3, -0.2], [-0.4, 0.3, -0.2]],
        }
    }
}

impl Altimeters {
    /// Checks every field; the mounts must span a plane (not on one line).
    pub fn validate(&self) -> Result<(), FieldError> {
        super::sensor::positive_at_most("rate", self.rate, 1e4)?;
        super::sensor::positive_at_most("sigma", self.sigma, 1e3)?;
        super::sensor::positive_at_most("max_range", self.max_range, 1e3)?;
        for (k, m) in self.mounts.iter().enumerate() {
            for (i, x) in m.iter().enumerate() {
                finite(&format!("mounts[{k}][{i}]"), *x)?;
                if x.abs() > 100.0 {
                    return Err(FieldError::new(format!("mounts[{k}][{i}]"), format!("{x} m is off the vehicle")));
                }
            }
        }
        let [a, b, c] = self.mounts.map(Vector3::from);
        let area = (b - a).cross(&(c - a));
        if area.z.abs() < 1e-3 {
            return Err(FieldError::new(
                "mounts",
                "the three altimeters must not stand on one line seen from above: their returns could not fix a plane",
            ));
        }
        Ok(())
    }

    /// Beam direction (body frame): up.
    pub fn direction() -> Vector3<f64> {
        Vector3::new(0.0, 0.0, -1.0)
    }
}

/// The rays of one range array: mounting points and directions, body frame.
pub fn rays(alt: &Altimeters, dvl: &Dvl, above: bool) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    if above {
        alt.mounts.iter().map(|m| (Vector3::from(*m), Altimeters::direction())).collect()
    } else {
        (0..4).map(|i| (Vector3::zeros(), dvl.beam(i))).collect()
    }
}

/// The surface as the ranges see it, in the NED frame at the vehicle: its depth offset
/// from the vehicle straight above or below it (m, positive down), and its depth gradient
/// `(d depth/dn, d depth/de)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    /// Depth of the surface at the vehicle's `(n, e)` minus the vehicle's depth.
    pub offset: f64,
    /// Gradient of the surface's depth.
    pub gradient: [f64; 2],
}

/// The least-squares plane `depth = c0 + c1 n + c2 e` through the points the `ranges` hit
/// (`rays` as [`rays`] gives them, rotated to NED by `r`); `None` with fewer than three
/// returns or points that fix no plane.
pub fn surface_patch(rays: &[(Vector3<f64>, Vector3<f64>)], ranges: &[f64], r: &Matrix3<f64>) -> Option<Patch> {
    let points: Vec<Vector3<f64>> = rays
        .iter()
        .zip(ranges)
        .filter(|(_, d)| **d >= 0.0)
        .map(|((m, u), d)| r * (m + u * *d))
        .collect();
    if points.len() < 3 {
        return None;
    }
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for p in &points {
        let row = Vector3::new(1.0, p.x, p.y);
        a += row * row.transpose();
        b += row * p.z;
    }
    let c = a.lu().solve(&b).filter(|c| c.iter().all(|x| x.is_finite()))?;
    Some(Patch {
        offset: c[0],
        gradient: [c[1], c[2]],
    })
}
