//! Surfaces an altimeter sees (sec. 4.1.3, 5.3): the bowl-shaped TRANSDEC pool bottom below
//! the vehicle and a ship hull above it (a Wigley hull, a standard analytic hull form, or
//! any hull as an STL mesh).

use crate::scenario::limits::{magnitude, positive_at_most, MAX_DEPTH, MAX_DISTANCE};
use serde::{Deserialize, Serialize};

/// A surface, as depth (m, positive down) over the horizontal plane.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Surface {
    /// The pool's bottom.
    Bowl(Bowl),
    /// A ship's hull.
    WigleyHull(WigleyHull),
    /// A ship's hull from an STL file.
    Mesh(super::hull::MeshHull),
}

impl<'de> Deserialize<'de> for Surface {
    /// By `kind`, the rest of the table read with its own path ([`crate::scenario::tagged`]).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use crate::scenario::tagged::{body, take_tag};
        const KINDS: &[&str] = &["bowl", "wigley-hull", "mesh"];
        let mut table = toml::Table::deserialize(d)?;
        match take_tag::<D::Error>(&mut table, "kind", KINDS)?.as_str() {
            "bowl" => body(table).map(Surface::Bowl),
            "wigley-hull" => body(table).map(Surface::WigleyHull),
            "mesh" => body(table).map(Surface::Mesh),
            other => Err(serde::de::Error::unknown_variant(other, KINDS)),
        }
    }
}

/// An elliptic-paraboloid bowl: `rim + (centre - rim)(1 - rho^2)` for `rho <= 1`, where
/// `rho^2 = ((n - n0)/a)^2 + ((e - e0)/b)^2`; `rim` outside. TRANSDEC: 300 ft x 200 ft,
/// 38 ft (11.6 m) deep at the centre, 16 ft (4.9 m) at the rim.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bowl {
    /// Centre `[n0, e0]` (m).
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub centre: [f64; 2],
    /// Half-length along north (m).
    pub half_length: f64,
    /// Half-width along east (m).
    pub half_width: f64,
    /// Depth at the centre (m).
    pub centre_depth: f64,
    /// Depth at the rim (m).
    pub rim_depth: f64,
}

/// A Wigley hull along north: half-breadth `y = B/2 (1 - (2x/L)^2)(1 - (z/T)^2)`; the
/// depth of the hull bottom over `(x, y)` is `T sqrt(1 - |y| / (B/2 (1 - (2x/L)^2)))`,
/// 0 outside the hull's footprint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WigleyHull {
    /// Midship position `[n0, e0]` (m).
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub centre: [f64; 2],
    /// Length `L` (m).
    pub length: f64,
    /// Beam `B` (m).
    pub beam: f64,
    /// Draft `T` (m).
    pub draft: f64,
}

/// The surface's horizontal position, within the bound of any position (a surface
/// 1e300 m away is no pool or hull a vehicle meets).
fn centre_within(centre: [f64; 2]) -> Result<(), crate::kernel::FieldError> {
    magnitude("centre[0]", centre[0], MAX_DISTANCE, "m")?;
    magnitude("centre[1]", centre[1], MAX_DISTANCE, "m")?;
    Ok(())
}

impl Bowl {
    fn validate(&self) -> Result<(), crate::kernel::FieldError> {
        centre_within(self.centre)?;
        positive_at_most("half_length", self.half_length, MAX_DISTANCE, "m")?;
        positive_at_most("half_width", self.half_width, MAX_DISTANCE, "m")?;
        positive_at_most("centre_depth", self.centre_depth, MAX_DEPTH, "m")?;
        positive_at_most("rim_depth", self.rim_depth, MAX_DEPTH, "m")?;
        if self.rim_depth > self.centre_depth {
            return Err(crate::kernel::FieldError::new(
                "rim_depth",
                format!(
                    "{} m is deeper than the centre ({} m): a bowl is deepest at its centre",
                    self.rim_depth, self.centre_depth
                ),
            ));
        }
        Ok(())
    }

    fn depth(&self, n: f64, e: f64) -> f64 {
        let rho2 = ((n - self.centre[0]) / self.half_length).powi(2) + ((e - self.centre[1]) / self.half_width).powi(2);
        self.rim_depth + (self.centre_depth - self.rim_depth) * (1.0 - rho2).max(0.0)
    }
}

impl WigleyHull {
    fn validate(&self) -> Result<(), crate::kernel::FieldError> {
        centre_within(self.centre)?;
        positive_at_most("length", self.length, MAX_DISTANCE, "m")?;
        positive_at_most("beam", self.beam, MAX_DISTANCE, "m")?;
        positive_at_most("draft", self.draft, MAX_DEPTH, "m")?;
        Ok(())
    }

    fn depth(&self, n: f64, e: f64) -> f64 {
        let x = n - self.centre[0];
        let y = (e - self.centre[1]).abs();
        let half = 0.5 * self.beam * (1.0 - (2.0 * x / self.length).powi(2));
        if half <= 0.0 || y >= half {
            0.0
        } else {
            self.draft * (1.0 - y / half).sqrt()
        }
    }
}

impl Surface {
    /// Checks the geometry: every number finite, lengths and depths positive and within
    /// the physical bounds of positions and depths ([`crate::scenario::limits`]), the rim
    /// no deeper than the centre of a bowl; names the first field that is not.
    pub fn validate(&self) -> Result<(), crate::kernel::FieldError> {
        match self {
            Surface::Bowl(b) => b.validate(),
            Surface::WigleyHull(h) => h.validate(),
            Surface::Mesh(m) => match &m.mesh {
                Some(_) => Ok(()),
                None => Err(crate::kernel::FieldError::new("file", format!("{} has not been read", m.file))),
            },
        }
    }

    /// Depth of the surface at `(n, e)`.
    pub fn depth(&self, n: f64, e: f64) -> f64 {
        match self {
            Surface::Bowl(b) => b.depth(n, e),
            Surface::WigleyHull(h) => h.depth(n, e),
            Surface::Mesh(m) => m.mesh.as_ref().map_or(0.0, |t| t.depth(n, e)),
        }
    }

    /// `(d depth/dn, d depth/de)` by central differences of 1 mm (the surface is a terrain
    /// map here, as an altimeter-derived estimate would be).
    pub fn gradient(&self, n: f64, e: f64) -> [f64; 2] {
        let h = 1e-3;
        [
            (self.depth(n + h, e) - self.depth(n - h, e)) / (2.0 * h),
            (self.depth(n, e + h) - self.depth(n, e - h)) / (2.0 * h),
        ]
    }

    /// Roll and pitch that put the vehicle parallel to the surface at `(n, e)` when heading
    /// `psi` ([`parallel_attitude`] of the surface's gradient there).
    pub fn parallel_attitude(&self, n: f64, e: f64, psi: f64, limit: f64) -> [f64; 2] {
        parallel_attitude(self.gradient(n, e), psi, limit)
    }

    /// Whether the surface is above the vehicle (a hull) rather than below (a bottom).
    pub fn is_above(&self) -> bool {
        matches!(self, Surface::WigleyHull(_) | Surface::Mesh(_))
    }
}

/// Roll and pitch that put the vehicle parallel to a surface of depth gradient `[gn, ge]`
/// when heading `psi`, each clipped to +-`limit` rad: pitch `-atan(slope ahead)`, roll
/// `atan(slope to starboard)`.
pub fn parallel_attitude([gn, ge]: [f64; 2], psi: f64, limit: f64) -> [f64; 2] {
    let (sp, cp) = libm::sincos(psi);
    let ahead = gn * cp + ge * sp;
    let right = -gn * sp + ge * cp;
    [libm::atan(right).clamp(-limit, limit), (-libm::atan(ahead)).clamp(-limit, limit)]
}
