//! What the AUV's range sensors see: the scenario's surfaces (a pool bottom below, a hull
//! above) and, if stated, a flat seafloor. Rays meet a mesh's triangles exactly; through
//! an analytic surface's depth map they are marched and the first crossing is bisected.

use crate::navigation::truth::{Hit, Scene};
use crate::vehicles::auv::surface::Surface;
use nalgebra::Vector3;

/// March step along a ray (m), for rays up to [`MAX_MARCH_STEPS`] steps long; a longer ray
/// (a far transponder's path) takes that many steps of its length over them.
pub const RAY_STEP: f64 = 0.1;
/// Most steps one ray is marched in.
pub const MAX_MARCH_STEPS: usize = 4000;
/// Bisection steps on a crossing (to about 1e-7 m).
const BISECTIONS: usize = 20;

/// The AUV's scene.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvScene {
    /// The scenario's surfaces.
    pub surfaces: Vec<Surface>,
    /// A flat seafloor's depth (m), if any.
    pub seafloor: Option<f64>,
}

/// Whether `p` is inside the solid of `s`: below a bottom, or above a hull's underside.
fn inside(s: &Surface, p: &Vector3<f64>) -> bool {
    let depth = s.depth(p.x, p.y);
    if s.is_above() {
        p.z < depth
    } else {
        p.z > depth
    }
}

/// The unit normal of `s`'s depth map at `(n, e)`.
fn normal(s: &Surface, n: f64, e: f64) -> Vector3<f64> {
    let [gn, ge] = s.gradient(n, e);
    Vector3::new(-gn, -ge, 1.0).normalize()
}

fn march(s: &Surface, origin: &Vector3<f64>, dir: &Vector3<f64>, max: f64) -> Option<Hit> {
    if inside(s, origin) {
        return None;
    }
    if !max.is_finite() || max <= 0.0 {
        return None;
    }
    let step = RAY_STEP.max(max / MAX_MARCH_STEPS as f64);
    let steps = ((max / step).ceil() as usize).min(MAX_MARCH_STEPS);
    let mut lo = 0.0;
    for k in 1..=steps {
        let hi = (k as f64 * step).min(max);
        if inside(s, &(origin + dir * hi)) {
            let (mut a, mut b) = (lo, hi);
            for _ in 0..BISECTIONS {
                let mid = 0.5 * (a + b);
                if inside(s, &(origin + dir * mid)) {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            let at = origin + dir * b;
            return Some(Hit {
                range: b,
                normal: normal(s, at.x, at.y),
            });
        }
        lo = hi;
    }
    None
}

impl Scene for AuvScene {
    fn ray(&self, origin: &Vector3<f64>, dir: &Vector3<f64>, max: f64) -> Option<Hit> {
        let floor = self.seafloor.and_then(|d| {
            (dir.z > 0.0 && origin.z < d).then(|| Hit {
                range: (d - origin.z) / dir.z,
                normal: Vector3::new(0.0, 0.0, 1.0),
            })
        });
        self.surfaces
            .iter()
            .filter_map(|s| match s {
                Surface::Mesh(m) => m.mesh.as_ref().and_then(|t| t.ray(origin, dir, max)),
                _ => march(s, origin, dir, max),
            })
            .chain(floor.filter(|h| h.range <= max))
            .min_by(|a, b| a.range.total_cmp(&b.range))
    }
}
