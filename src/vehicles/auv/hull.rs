//! A ship's hull as a triangle mesh (sec. 3.4: the simulator takes the hull as a binary
//! STL file). The mesh is read with `stl_io` (binary or ASCII STL), every vertex checked;
//! rays are cast against its triangles exactly (Moller-Trumbore), through a grid of the
//! triangles' horizontal footprints. The project writes its own hull: [`wigley_triangles`]
//! meshes the Wigley hull form, and `examples/wigley_hull.rs` writes it as the STL file the
//! hull scenario uses.

use crate::navigation::truth::Hit;
use crate::scenario::limits::MAX_DEPTH;
use crate::scenario::{FieldError, Files};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Largest STL file read (bytes).
pub const MAX_STL_BYTES: u64 = 64 << 20;
/// Most triangles in a mesh.
pub const MAX_TRIANGLES: usize = 500_000;
/// Side of a grid cell (m), at the least.
const CELL: f64 = 1.0;
/// Most grid cells along a side (a larger mesh gets larger cells).
const MAX_CELLS_PER_SIDE: usize = 1024;
/// Most (triangle, cell) entries of the grid.
pub const MAX_GRID_ENTRIES: usize = 20_000_000;
/// Largest horizontal extent of a mesh (m).
pub const MAX_EXTENT: f64 = 10_000.0;

/// A mesh the grid cannot hold.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// Its footprint spans more than [`MAX_EXTENT`].
    #[error("its footprint spans {0:.0} m, more than {MAX_EXTENT} m")]
    TooWide(f64),
    /// Its triangles cover more grid cells than [`MAX_GRID_ENTRIES`] in all.
    #[error("its triangles cover more than {MAX_GRID_ENTRIES} grid cells in all")]
    TooManyEntries,
}

/// A hull from an STL file, placed in the NED frame: its vertices are `(x, y, z)` =
/// `(north, east, down)` about `origin`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshHull {
    /// The STL file, relative to the scenario's folder.
    pub file: String,
    /// Where the mesh's origin lies (NED, m).
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub origin: [f64; 3],
    /// The triangles, once read.
    #[serde(skip)]
    pub mesh: Option<Arc<TriMesh>>,
}

/// Triangles and the grid of their horizontal footprints.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    triangles: Vec<[Vector3<f64>; 3]>,
    /// Smallest depth of a vertex (m).
    top: f64,
    /// Side of a grid cell (m).
    cell: f64,
    min: [f64; 2],
    dims: [usize; 2],
    cells: Vec<Vec<u32>>,
}

impl TriMesh {
    /// The mesh of `triangles` (NED, every coordinate finite).
    pub fn new(triangles: Vec<[Vector3<f64>; 3]>) -> Result<Self, MeshError> {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for v in triangles.iter().flatten() {
            for i in 0..2 {
                lo[i] = lo[i].min(v[i]);
                hi[i] = hi[i].max(v[i]);
            }
        }
        if triangles.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if extent.is_nan() || extent > MAX_EXTENT {
            return Err(MeshError::TooWide(extent));
        }
        let cell = CELL.max(extent / MAX_CELLS_PER_SIDE as f64);
        let dims = [0, 1].map(|i| (((hi[i] - lo[i]) / cell).floor() as usize + 1).min(MAX_CELLS_PER_SIDE + 1));
        let mut cells = vec![Vec::new(); dims[0] * dims[1]];
        let mut entries = 0usize;
        for (k, t) in triangles.iter().enumerate() {
            let (a, b) = (
                [0, 1].map(|i| t.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min)),
                [0, 1].map(|i| t.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max)),
            );
            let [i0, j0] = [0, 1].map(|i| (((a[i] - lo[i]) / cell).floor() as usize).min(dims[i] - 1));
            let [i1, j1] = [0, 1].map(|i| (((b[i] - lo[i]) / cell).floor() as usize).min(dims[i] - 1));
            entries += (i1 - i0 + 1) * (j1 - j0 + 1);
            if entries > MAX_GRID_ENTRIES {
                return Err(MeshError::TooManyEntries);
            }
            for i in i0..=i1 {
                for j in j0..=j1 {
                    cells[i * dims[1] + j].push(k as u32);
                }
            }
        }
        let top = triangles.iter().flatten().map(|v| v.z).fold(0.0, f64::min);
        Ok(TriMesh {
            triangles,
            top,
            cell,
            min: lo,
            dims,
            cells,
        })
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether it has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    fn cell(&self, n: f64, e: f64) -> Option<(usize, usize)> {
        let i = (n - self.min[0]) / self.cell;
        let j = (e - self.min[1]) / self.cell;
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.dims[0] && (j as usize) < self.dims[1]).then_some((i as usize, j as usize))
    }

    /// Where the ray from `o` along unit `d` first meets a triangle within `max` m.
    pub fn ray(&self, o: &Vector3<f64>, d: &Vector3<f64>, max: f64) -> Option<Hit> {
        let end = o + d * max;
        let clamp = |x: f64, i: usize| (((x - self.min[i]) / self.cell).floor().max(0.0) as usize).min(self.dims[i] - 1);
        let (i0, i1) = (clamp(o.x.min(end.x), 0), clamp(o.x.max(end.x), 0));
        let (j0, j1) = (clamp(o.y.min(end.y), 1), clamp(o.y.max(end.y), 1));
        if o.x.max(end.x) < self.min[0] || o.y.max(end.y) < self.min[1] {
            return None;
        }
        let mut best: Option<Hit> = None;
        for i in i0..=i1 {
            for j in j0..=j1 {
                for &k in &self.cells[i * self.dims[1] + j] {
                    let t = &self.triangles[k as usize];
                    if let Some(r) = intersect(o, d, t).filter(|r| *r <= max && best.is_none_or(|b| *r < b.range)) {
                        best = Some(Hit {
                            range: r,
                            normal: (t[1] - t[0]).cross(&(t[2] - t[0])).normalize(),
                        });
                    }
                }
            }
        }
        best
    }

    /// Depth (m) of the mesh's lowest point over `(n, e)` (the hull's underside there),
    /// 0 where the mesh is not over it.
    pub fn depth(&self, n: f64, e: f64) -> f64 {
        let Some((i, j)) = self.cell(n, e) else {
            return 0.0;
        };
        let start = self.top - 1.0;
        let (o, down) = (Vector3::new(n, e, start), Vector3::new(0.0, 0.0, 1.0));
        self.cells[i * self.dims[1] + j]
            .iter()
            .filter_map(|&k| intersect(&o, &down, &self.triangles[k as usize]))
            .map(|r| start + r)
            .fold(0.0, f64::max)
    }
}

/// Moller-Trumbore: the distance along the ray to triangle `t`, if it meets it ahead.
fn intersect(o: &Vector3<f64>, d: &Vector3<f64>, t: &[Vector3<f64>; 3]) -> Option<f64> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = o - t[0];
    let u = s.dot(&p) / det;
    // edges and vertices shared by two faces belong to both (no cracks between them)
    const EDGE: f64 = 1e-9;
    if !(-EDGE..=1.0 + EDGE).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = d.dot(&q) / det;
    if v < -EDGE || u + v > 1.0 + EDGE {
        return None;
    }
    let r = e2.dot(&q) / det;
    (r > 1e-9).then_some(r)
}

impl MeshHull {
    /// Reads its STL file from `files` (at most [`MAX_STL_BYTES`], [`MAX_TRIANGLES`], every
    /// coordinate finite) and places it at `origin`.
    pub fn load(&mut self, files: Files<'_>) -> Result<(), FieldError> {
        for (i, x) in self.origin.iter().enumerate() {
            crate::scenario::finite(&format!("origin[{i}]"), *x)?;
            if x.abs() > 1e6 {
                return Err(FieldError::new(
                    format!("origin[{i}]"),
                    format!("{x} m is more than 1e6 m from the origin"),
                ));
            }
        }
        let bytes = files
            .read_bytes(&self.file, MAX_STL_BYTES)
            .map_err(|e| FieldError::new("file", e.reason))?;
        let bad = |reason: String| FieldError::new("file", format!("{}: {reason}", self.file));
        let mut cursor = std::io::Cursor::new(bytes);
        let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| bad(format!("not an STL file: {e}")))?;
        let origin = Vector3::from(self.origin);
        let mut triangles = Vec::new();
        for (k, t) in reader.enumerate() {
            if k >= MAX_TRIANGLES {
                return Err(bad(format!("more than {MAX_TRIANGLES} triangles")));
            }
            let t = t.map_err(|e| bad(format!("triangle {k} cannot be read: {e}")))?;
            let v = t.vertices.map(|v| Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64));
            if v.iter().any(|v| !v.iter().all(|x| x.is_finite())) {
                return Err(bad(format!("triangle {k} has a coordinate that is not finite")));
            }
            triangles.push(v.map(|v| v + origin));
        }
        if triangles.is_empty() {
            return Err(bad("no triangles".into()));
        }
        if let Some(k) = triangles.iter().position(|t| t.iter().any(|v| v.z.abs() > MAX_DEPTH)) {
            return Err(bad(format!(
                "triangle {k} has a vertex more than {MAX_DEPTH} m deep or high (placed at the origin)"
            )));
        }
        // what the altimeters see from below is the horizontal projection: a mesh whose
        // every triangle is degenerate or vertical has none, and B3 would follow no hull
        let projected = |[a, b, c]: &[Vector3<f64>; 3]| (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if triangles.iter().all(|t| projected(t) == 0.0) {
            return Err(bad(
                "no triangle covers any horizontal area (each is degenerate or vertical): the altimeters would see no hull".into(),
            ));
        }
        let mesh = TriMesh::new(triangles).map_err(|e| bad(e.to_string()))?;
        self.mesh = Some(Arc::new(mesh));
        Ok(())
    }
}

/// The Wigley hull `|y| = B/2 (1 - (2x/L)^2)(1 - (z/T)^2)` (x along the length, z down
/// from the waterline) as triangles: `nx` panels along the length and `nz` down each side,
/// and the deck closing it at the waterline; the midship at the origin.
pub fn wigley_triangles(length: f64, beam: f64, draft: f64, nx: usize, nz: usize) -> Vec<[Vector3<f64>; 3]> {
    let point = |i: usize, k: usize, side: f64| {
        let xi = -1.0 + 2.0 * i as f64 / nx as f64;
        let zeta = k as f64 / nz as f64;
        Vector3::new(
            0.5 * length * xi,
            side * 0.5 * beam * (1.0 - xi * xi) * (1.0 - zeta * zeta),
            draft * zeta,
        )
    };
    let mut out = Vec::new();
    for side in [1.0, -1.0] {
        for i in 0..nx {
            for k in 0..nz {
                let (a, b, c, d) = (
                    point(i, k, side),
                    point(i + 1, k, side),
                    point(i + 1, k + 1, side),
                    point(i, k + 1, side),
                );
                out.push([a, b, c]);
                out.push([a, c, d]);
            }
        }
    }
    for i in 0..nx {
        let (a, b, c, d) = (point(i, 0, 1.0), point(i + 1, 0, 1.0), point(i + 1, 0, -1.0), point(i, 0, -1.0));
        out.push([a, b, c]);
        out.push([a, c, d]);
    }
    // panels that collapsed to a line (at the bow, the stern and the keel) are not triangles
    out.retain(|t| (t[1] - t[0]).cross(&(t[2] - t[0])).norm() > 1e-12);
    out
}

/// `triangles` as a binary STL file.
pub fn stl_bytes(triangles: &[[Vector3<f64>; 3]]) -> std::io::Result<Vec<u8>> {
    let tri: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
            stl_io::Triangle {
                normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: t.map(|v| stl_io::Vertex::new([v.x as f32, v.y as f32, v.z as f32])),
            }
        })
        .collect();
    let mut out = Vec::new();
    stl_io::write_stl(&mut out, tri.iter())?;
    Ok(out)
}
