//! Ship hulls from STL files: the shipped mesh is the one the project generates; the mesh
//! and its ray casting agree with the analytic Wigley hull it was made from; B3 follows it
//! at its standoff on the range sensors alone; and hostile STL files are refused with the
//! field named, never a panic or an unbounded allocation.

use cfbs::checks::CheckId;
use cfbs::report::RunVerdict;
use cfbs::scenario::Files;
use cfbs::vehicles::auv::hull::{stl_bytes, wigley_triangles, MeshHull, TriMesh};
use cfbs::{load_scenario, parse_scenario_with};
use nalgebra::Vector3;
use std::path::Path;

const SCENARIO: &str = "scenarios/auv_hull_stl.toml";

fn wigley_depth(x: f64, y: f64) -> f64 {
    let half = 3.0 * (1.0 - (2.0 * x / 30.0).powi(2));
    if half <= 0.0 || y.abs() >= half {
        0.0
    } else {
        3.0 * (1.0 - y.abs() / half).sqrt()
    }
}

#[test]
fn the_shipped_hull_is_the_generated_one() {
    let shipped = std::fs::read("scenarios/hulls/wigley_30m.stl").unwrap();
    let generated = stl_bytes(&wigley_triangles(30.0, 6.0, 3.0, 40, 10)).unwrap();
    assert_eq!(shipped, generated, "regenerate with examples/wigley_hull.rs");
}

#[test]
fn the_mesh_and_its_rays_agree_with_the_analytic_hull() {
    let mesh = TriMesh::new(wigley_triangles(30.0, 6.0, 3.0, 40, 10)).unwrap();
    // at every vertex the mesh's underside is the analytic hull's
    for i in 1..40 {
        let x = -15.0 + 30.0 * i as f64 / 40.0;
        for k in 1..10 {
            let zeta = k as f64 / 10.0;
            let y = 3.0 * (1.0 - (x / 15.0).powi(2)) * (1.0 - zeta * zeta);
            for side in [1.0, -1.0] {
                let d = mesh.depth(x, side * y);
                assert!((d - 3.0 * zeta).abs() < 1e-9, "({x}, {y}): mesh {d}, hull {}", 3.0 * zeta);
            }
        }
    }
    // between vertices it is within the panels' chordal error; outside its footprint 0
    for (x, y) in [(0.0, 1.0), (5.3, -0.7), (-9.1, 1.9), (11.0, 0.3)] {
        let d = mesh.depth(x, y);
        assert!(
            (d - wigley_depth(x, y)).abs() < 0.12,
            "({x}, {y}): mesh {d}, hull {}",
            wigley_depth(x, y)
        );
    }
    assert_eq!(mesh.depth(0.0, 3.5), 0.0);
    assert_eq!(mesh.depth(16.0, 0.0), 0.0);
    // a ray straight up from below meets the underside at the mesh's depth; a slanted one
    // meets it on the hull (to the chordal error) and on the face it says
    let o = Vector3::new(2.0, 0.8, 8.0);
    let up = mesh.ray(&o, &Vector3::new(0.0, 0.0, -1.0), 30.0).unwrap();
    assert!((8.0 - up.range - mesh.depth(2.0, 0.8)).abs() < 1e-9);
    for dir in [
        Vector3::new(0.1, 0.1, -1.0),
        Vector3::new(-0.2, 0.1, -1.0),
        Vector3::new(0.1, -0.25, -1.0),
    ] {
        let d = dir.normalize();
        let h = mesh.ray(&o, &d, 30.0).unwrap();
        let p = o + d * h.range;
        assert!((p.z - wigley_depth(p.x, p.y)).abs() < 0.12, "{p:?}");
        assert!((p.z - mesh.depth(p.x, p.y)).abs() < 1e-6, "the hit is on the underside: {p:?}");
    }
    assert!(mesh.ray(&o, &Vector3::new(0.0, 0.0, 1.0), 30.0).is_none(), "nothing below");
}

#[test]
fn b3_follows_the_stl_hull_at_its_standoff_on_the_range_sensors() {
    let scn = load_scenario(Path::new(SCENARIO)).unwrap();
    let r = cfbs::run_scenario(&scn, SCENARIO, &[], None).unwrap();
    // every stability claim holds; the certified bounds are wider than the default
    // tolerances (docs/CHECKS.md, mission_outcome)
    assert_eq!(r.verdict, RunVerdict::NotVerified, "{}", r.markdown());
    let others: Vec<_> = r.checks.iter().filter(|c| c.name != "mission_outcome").cloned().collect();
    assert_eq!(RunVerdict::of(&others), RunVerdict::Passed, "{}", r.markdown());
    let m = r.mission.as_ref().unwrap();
    assert_eq!(
        m.arrivals.len(),
        3,
        "both legs under the hull and the step beneath the keel end at their waypoints"
    );
    assert_eq!(m.standoff_errors.len(), 2);
    assert!(m.standoff_errors.iter().all(|e| *e < 0.35), "{:?}", m.standoff_errors);
    let nav = r.checks.iter().find(|c| c.name == CheckId::NavigationConsistency).unwrap();
    assert!(nav.passed, "{}", nav.summary);
    // the hull blocks the paths to the transponders hung beside it from the far side of the
    // keel, and the filter stays consistent through the gaps
    let paths = &nav.figures["lbl_paths"];
    let (blocked, all) = (paths["blocked"].as_u64().unwrap(), paths["paths"].as_u64().unwrap());
    assert!(blocked > 100 && blocked < all / 2, "{paths}");
    assert!(
        nav.summary.contains(&format!("LBL: {blocked} of the {all} acoustic paths")),
        "{}",
        nav.summary
    );
}

fn scenario_with_file(dir: &Path, bytes: &[u8]) -> Result<cfbs::Scenario, cfbs::scenario::ScenarioError> {
    std::fs::write(dir.join("hull.stl"), bytes).unwrap();
    for f in ["vehicles/cetus2.toml", "gains/paper.toml"] {
        std::fs::create_dir_all(dir.join(f).parent().unwrap()).unwrap();
        std::fs::copy(Path::new("scenarios").join(f), dir.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(SCENARIO)
        .unwrap()
        .replace("hulls/wigley_30m.stl", "hull.stl");
    parse_scenario_with(&text, "t.toml", Files::Folder(dir))
}

#[test]
fn hostile_stl_files_are_refused_with_the_field_named() {
    let dir = tempfile::tempdir().unwrap();
    let good = stl_bytes(&wigley_triangles(30.0, 6.0, 3.0, 8, 4)).unwrap();
    assert!(scenario_with_file(dir.path(), &good).is_ok());
    let mut huge_count = vec![0u8; 84];
    huge_count[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    huge_count.extend_from_slice(&[0u8; 20]);
    let mut nan = good.clone();
    nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    let truncated = good[..good.len() - 7].to_vec();
    // finite but far: a footprint no grid should be made for
    let mut far = good.clone();
    far[84 + 12..84 + 16].copy_from_slice(&1e30f32.to_le_bytes());
    let mut deep = good.clone();
    deep[84 + 20..84 + 24].copy_from_slice(&1e30f32.to_le_bytes());
    let facet = |v: [[f32; 3]; 3]| {
        let vs: String = v.iter().map(|p| format!("vertex {} {} {}\n", p[0], p[1], p[2])).collect();
        format!("solid x\nfacet normal 0 0 1\nouter loop\n{vs}endloop\nendfacet\nendsolid x\n").into_bytes()
    };
    for (what, bytes) in [
        ("a vertex 1e30 m deep", deep),
        ("one degenerate triangle", facet([[0.0, 0.0, 1.0]; 3])),
        ("one vertical triangle", facet([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])),
        ("empty", Vec::new()),
        ("garbage", b"this is not a mesh".to_vec()),
        ("a header claiming 4 billion triangles", huge_count),
        ("a NaN vertex", nan),
        ("a truncated file", truncated),
        ("a vertex 1e30 m away", far),
        ("an ASCII file without facets", b"solid x\nendsolid x\n".to_vec()),
    ] {
        let e = scenario_with_file(dir.path(), &bytes)
            .err()
            .unwrap_or_else(|| panic!("{what} accepted"));
        assert_eq!(e.field, "surfaces.hull.file", "{what}: {} ({})", e.field, e.reason);
    }
    std::fs::remove_file(dir.path().join("hull.stl")).unwrap();
    let text = std::fs::read_to_string(SCENARIO)
        .unwrap()
        .replace("hulls/wigley_30m.stl", "missing.stl");
    let e = parse_scenario_with(&text, "t.toml", Files::Folder(dir.path())).unwrap_err();
    assert_eq!(e.field, "surfaces.hull.file", "{}", e.reason);
    for origin in [[f64::NAN, 0.0, 0.0], [1e9, 0.0, 0.0]] {
        let mut unread = MeshHull {
            file: "x.stl".into(),
            origin,
            mesh: None,
        };
        assert_eq!(unread.load(Files::Folder(dir.path())).unwrap_err().field, "origin[0]");
    }
}

#[test]
fn ranges_need_the_navigation_system() {
    let text = std::fs::read_to_string(SCENARIO).unwrap();
    let start = text.find("[navigation]").unwrap();
    let end = text.find("[[segment]]").unwrap();
    let without = format!("{}{}", &text[..start], &text[end..]);
    let e = parse_scenario_with(&without, "t.toml", Files::Folder(Path::new("scenarios"))).unwrap_err();
    assert!(e.field.ends_with("sensing"), "{}: {}", e.field, e.reason);
}
