//! Writes the hull mesh the STL hull scenario uses: a Wigley hull 30 m long, 6 m in beam
//! and 3 m in draft, 40 panels along its length and 10 down each side, as a binary STL
//! file. `cargo run --release --example wigley_hull -- scenarios/hulls/wigley_30m.stl`
//! writes the file the repository ships (`tests/hull.rs` checks that they are the same).

use cfbs::vehicles::auv::hull::{stl_bytes, wigley_triangles};

/// Length, beam, draft (m) and panels of the shipped hull.
pub const SHIPPED: (f64, f64, f64, usize, usize) = (30.0, 6.0, 3.0, 40, 10);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).ok_or("usage: wigley_hull OUT.stl")?;
    let (l, b, t, nx, nz) = SHIPPED;
    let triangles = wigley_triangles(l, b, t, nx, nz);
    std::fs::write(&path, stl_bytes(&triangles)?)?;
    println!("{path}: {} triangles", triangles.len());
    Ok(())
}
