//! `symmetry::detect_mirrors`: the reflection planes of meshes with known symmetry (ellipsoid,
//! box, sphere, gored canopy), none on an asymmetric mesh, and single-precision STL round-off.

use std::f64::consts::PI;
use std::time::Instant;

use glam::DVec3;
use paramass_bem::mesh::generate::{box_mesh, ellipsoid, icosphere};
use paramass_bem::mesh::io::{parse_mesh, write_stl_binary, Format};
use paramass_bem::problem::DETECT_TOLERANCE;
use paramass_bem::symmetry::{detect_mirrors, MirrorPlane};
use paramass_bem::Mesh;

/// Whether one of `planes` has the normal `n` (up to sign, to 1e-6) through `point` (1e-6).
fn has(planes: &[MirrorPlane], point: DVec3, n: DVec3) -> bool {
    let n = n.normalize();
    planes.iter().any(|p| {
        p.normal.cross(n).length() < 1e-6
            && (p.point - point).dot(n).abs() < 1e-6 * (1.0 + point.length())
    })
}

fn assert_unit(planes: &[MirrorPlane]) {
    for p in planes {
        assert!((p.normal.length() - 1.0).abs() < 1e-12, "{p:?}");
        assert!(p.point.is_finite(), "{p:?}");
    }
}

#[test]
fn ellipsoid_3_2_1_has_its_three_principal_planes() {
    let c = DVec3::new(0.4, -1.3, 2.0);
    let m = ellipsoid(DVec3::new(3.0, 2.0, 1.0), 8)
        .unwrap()
        .translated(c);
    let planes = detect_mirrors(&m, DETECT_TOLERANCE);
    assert_unit(&planes);
    assert_eq!(planes.len(), 3, "{planes:?}");
    for n in [DVec3::X, DVec3::Y, DVec3::Z] {
        assert!(has(&planes, c, n), "{n} missing: {planes:?}");
    }
}

#[test]
fn box_with_unequal_sides_has_three_planes() {
    let m = box_mesh(DVec3::new(3.0, 2.0, 1.2), 12).unwrap();
    let planes = detect_mirrors(&m, DETECT_TOLERANCE);
    assert_unit(&planes);
    assert_eq!(planes.len(), 3, "{planes:?}");
    for n in [DVec3::X, DVec3::Y, DVec3::Z] {
        assert!(has(&planes, DVec3::ZERO, n), "{n} missing: {planes:?}");
    }
}

#[test]
fn icosphere_has_at_least_the_coordinate_planes() {
    let m = icosphere(1.5, 6).unwrap();
    let planes = detect_mirrors(&m, DETECT_TOLERANCE);
    assert_unit(&planes);
    for n in [DVec3::X, DVec3::Y, DVec3::Z] {
        assert!(has(&planes, DVec3::ZERO, n), "{n} missing: {planes:?}");
    }
    // No more than the 15 planes of the icosahedral group, and no duplicates.
    assert!(planes.len() <= 15, "{}", planes.len());
    for (i, a) in planes.iter().enumerate() {
        for b in &planes[i + 1..] {
            assert!(
                a.normal.cross(b.normal).length() > 1e-3,
                "duplicate {a:?} {b:?}"
            );
        }
    }
}

/// A gored canopy about the x axis: a vented meridian revolved over `gores` gores of `per`
/// panel columns each, the radius bulged by `1 + b sin(pi j / per)` across each gore
/// (symmetric about the gore centre line), quadrilaterals. Its symmetry group is `D_gores`:
/// `gores` mirror planes through the axis (gore centre lines and seams).
fn gored(gores: usize, per: usize, rows: usize, b: f64) -> Mesh {
    let cols = gores * per;
    let mut v = Vec::new();
    for i in 0..=rows {
        let t = 0.1 + 0.9 * i as f64 / rows as f64; // vent at t = 0.1
        let (x, r) = (0.6 * (1.0 - t * t), 1.0 * (t * PI / 2.0).sin());
        for c in 0..cols {
            let phi = 2.0 * PI * c as f64 / cols as f64;
            let j = c % per;
            let rr = r * (1.0 + b * (PI * j as f64 / per as f64).sin());
            v.push(DVec3::new(x, rr * phi.cos(), rr * phi.sin()));
        }
    }
    let id = |i: usize, c: usize| i * cols + c % cols;
    let mut f = Vec::new();
    for i in 0..rows {
        for c in 0..cols {
            f.push([id(i, c), id(i, c + 1), id(i + 1, c + 1), id(i + 1, c)]);
        }
    }
    Mesh::new(v, &f).unwrap()
}

#[test]
fn twenty_gore_canopy_has_twenty_planes_through_its_axis() {
    let m = gored(20, 6, 40, 0.08);
    let planes = detect_mirrors(&m, DETECT_TOLERANCE);
    assert_unit(&planes);
    assert_eq!(planes.len(), 20, "{planes:?}");
    for p in &planes {
        assert!(
            p.normal.x.abs() < 1e-9,
            "plane not through the x axis: {p:?}"
        );
        assert!(p.point.y.abs() < 1e-9 && p.point.z.abs() < 1e-9, "{p:?}");
    }
    // Every 9 degrees: the gore centre lines and the seams.
    for k in 0..20 {
        let phi = PI * k as f64 / 20.0;
        let n = DVec3::new(0.0, -phi.sin(), phi.cos());
        assert!(
            has(&planes, planes[0].point, n),
            "plane at {} deg missing",
            9 * k
        );
    }
    // Without the bulge the mesh is a body of revolution with 120 sectors: 120 planes.
    let smooth = gored(20, 6, 10, 0.0);
    assert_eq!(detect_mirrors(&smooth, DETECT_TOLERANCE).len(), 120);
}

/// A deterministic pseudo-random number in [-1, 1) (SplitMix64).
fn jitter(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn jittered_ellipsoid_has_none() {
    let m = ellipsoid(DVec3::new(3.0, 2.0, 1.0), 6).unwrap();
    let mut s = 7u64;
    let v: Vec<DVec3> = m
        .vertices
        .iter()
        .map(|&p| p + DVec3::new(jitter(&mut s), jitter(&mut s), jitter(&mut s)) * 1e-3)
        .collect();
    let faces: Vec<Vec<usize>> = m.panels.iter().map(|p| p.node_slice().to_vec()).collect();
    let jittered = Mesh::new(v, &faces).unwrap();
    assert!(detect_mirrors(&jittered, DETECT_TOLERANCE).is_empty());
    // The same jitter on the canopy (a degenerate second moment: the axis-plane candidates).
    let c = gored(20, 4, 12, 0.08);
    let v: Vec<DVec3> = c
        .vertices
        .iter()
        .map(|&p| p + DVec3::new(jitter(&mut s), jitter(&mut s), jitter(&mut s)) * 1e-3)
        .collect();
    let faces: Vec<Vec<usize>> = c.panels.iter().map(|p| p.node_slice().to_vec()).collect();
    assert!(detect_mirrors(&Mesh::new(v, &faces).unwrap(), DETECT_TOLERANCE).is_empty());
}

#[test]
fn single_precision_stl_keeps_its_planes_within_the_tolerance() {
    // Off the origin, so that rounding to f32 is not itself symmetric.
    let c = DVec3::new(10.3, -2.1, 0.7);
    let m = ellipsoid(DVec3::new(3.0, 2.0, 1.0), 8)
        .unwrap()
        .translated(c);
    let read = parse_mesh(&write_stl_binary(&m), Format::Stl, "e.stl").unwrap();
    let planes = detect_mirrors(&read, DETECT_TOLERANCE);
    assert_eq!(planes.len(), 3, "{planes:?}");
    for p in &planes {
        let a = p.normal.abs().max_element();
        assert!(a > 1.0 - 1e-6, "{p:?}");
        assert!((p.point - c).length() < 1e-5, "{p:?}");
    }
    // A tolerance far below single precision rejects them: the check can fail.
    assert!(detect_mirrors(&read, 1e-12).len() < 3);
}

#[test]
fn degenerate_inputs_give_none_without_panicking() {
    let empty = Mesh {
        vertices: Vec::new(),
        panels: Vec::new(),
    };
    assert!(detect_mirrors(&empty, DETECT_TOLERANCE).is_empty());
    let m = box_mesh(DVec3::new(3.0, 2.0, 1.2), 4).unwrap();
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY, 0.5] {
        assert!(detect_mirrors(&m, t).is_empty(), "tolerance {t}");
    }
    // One triangle: it is its own mirror image in the plane through its altitude (isosceles).
    let tri = Mesh::new(
        vec![
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
        ],
        &[[0, 1, 2]],
    )
    .unwrap();
    let planes = detect_mirrors(&tri, DETECT_TOLERANCE);
    assert!(
        has(&planes, DVec3::new(0.0, 2.0 / 3.0, 0.0), DVec3::X),
        "{planes:?}"
    );
    assert!(
        has(&planes, DVec3::new(0.0, 2.0 / 3.0, 0.0), DVec3::Z),
        "{planes:?}"
    );
    let mut nan = m.clone();
    nan.vertices[0].x = f64::NAN;
    assert!(detect_mirrors(&nan, DETECT_TOLERANCE).is_empty());
}

#[test]
#[ignore = "timing, run with --ignored --nocapture"]
fn detection_time_on_twenty_thousand_panels() {
    let m = gored(20, 8, 125, 0.08); // 20 000 quadrilaterals
    let tri = parse_mesh(&write_stl_binary(&m), Format::Stl, "c.stl").unwrap(); // 40 000 triangles
    let e = ellipsoid(DVec3::new(3.0, 2.0, 1.0), 32).unwrap(); // 20 480 triangles
    for (name, mesh) in [
        ("canopy quads", &m),
        ("canopy STL", &tri),
        ("ellipsoid", &e),
    ] {
        let t = Instant::now();
        let p = detect_mirrors(mesh, DETECT_TOLERANCE);
        println!(
            "{name}: {} panels, {} planes, {:.3} s",
            mesh.len(),
            p.len(),
            t.elapsed().as_secs_f64()
        );
    }
    let t = Instant::now();
    let rc = paramass_bem::mesh::recombine::recombine_triangles(&tri).unwrap();
    let p = detect_mirrors(&rc.mesh, DETECT_TOLERANCE);
    println!(
        "canopy STL recombined: {} panels, {} planes, {:.3} s",
        rc.mesh.len(),
        p.len(),
        t.elapsed().as_secs_f64()
    );
}

/// With the mesh's verified cyclic symmetry, the planes through its axis follow from one of
/// them (the dihedral group): the same planes as the plain search, each verified panel by panel.
#[test]
fn cyclic_shortcut_finds_the_same_planes() {
    use paramass_bem::mesh::generate::sphere_latlong;
    use paramass_bem::symmetry::{detect_cyclic, detect_mirrors_with};
    for (nt, np) in [(32, 64), (12, 30)] {
        let mesh = sphere_latlong(1.0, nt, np).unwrap();
        let cy = detect_cyclic(&mesh, DETECT_TOLERANCE, 720).expect("cyclic");
        let plain = detect_mirrors(&mesh, DETECT_TOLERANCE);
        let fast = detect_mirrors_with(&mesh, DETECT_TOLERANCE, Some(&cy));
        println!(
            "{nt}x{np}: order {}, {} planes plain, {} with the shortcut",
            cy.order,
            plain.len(),
            fast.len()
        );
        assert_eq!(plain.len(), fast.len());
        assert!(plain.len() > np / 2, "{}", plain.len());
        for p in &plain {
            assert!(has(&fast, p.point, p.normal), "{p:?}");
        }
        assert_unit(&fast);
    }
}
