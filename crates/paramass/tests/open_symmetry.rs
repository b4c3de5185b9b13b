//! Block-circulant (cyclic-symmetry) open-shell solver.
//!
//! Oracles: (a) the dense solver `solve_open` on the same meshes (the circulant method is an
//! exact rearrangement of the same linear system, Davis, *Circulant Matrices*, sec. 5.6);
//! (b) the thin disk, broadside `(8/3) rho a^3` and rotation about a diameter `(16/45) rho a^5`
//! (Lamb, *Hydrodynamics*, art. 108); the hemispherical shell from the independent axisymmetric
//! Galerkin solver `paramass_bem::axisym` (curved elements, graded mesh); (d) gored canopies
//! against the round canopy of the same meridian (axisymmetric solver).
//!
//! (These tests live in the parachute crate because they use its gored-canopy generator; the
//! solver is `paramass_bem::symmetry`, which knows nothing about parachutes.)

use std::f64::consts::PI;

use glam::DVec3;
use paramass::canopy::shape::{GoredCanopy, InflatedCanopy};
use paramass_bem::axisym::{self, AxisymOptions, Meridian, Spacing};
use paramass_bem::open_shell::{generate, solve_open, EdgeTreatment, OpenSolution};
use paramass_bem::symmetry::{detect_order, sector_ordering, solve_open_symmetric, CyclicSymmetry};
use paramass_bem::{AddedMass, Mesh};

fn sym(mesh: &Mesh, n: usize, reference: DVec3) -> OpenSolution {
    solve_open_symmetric(
        mesh,
        1.0,
        reference,
        EdgeTreatment::default(),
        &CyclicSymmetry::about_x(n),
        None,
    )
    .unwrap()
}

fn dense(mesh: &Mesh, reference: DVec3) -> OpenSolution {
    solve_open(mesh, 1.0, reference, EdgeTreatment::default(), None).unwrap()
}

/// Every entry within `1e-9` relative (plus `1e-12` of the largest entry for the entries that
/// vanish by symmetry and are pure round-off), and the doublet strengths likewise.
fn assert_same(a: &OpenSolution, b: &OpenSolution, what: &str) {
    let scale = (1..=6)
        .flat_map(|i| (1..=6).map(move |j| (i, j)))
        .map(|(i, j)| b.added_mass.get(i, j).abs())
        .fold(0.0, f64::max);
    assert!(scale > 0.0);
    for i in 1..=6 {
        for j in 1..=6 {
            let (x, y) = (a.added_mass.get(i, j), b.added_mass.get(i, j));
            assert!(
                (x - y).abs() <= 1e-9 * y.abs() + 1e-12 * scale,
                "{what}: lambda{i}{j} circulant {x} vs dense {y}"
            );
        }
    }
    let mu_scale = b
        .doublet
        .iter()
        .flatten()
        .fold(0.0f64, |s, v| s.max(v.abs()));
    for (p, (x, y)) in a.doublet.iter().zip(&b.doublet).enumerate() {
        for k in 0..6 {
            assert!(
                (x[k] - y[k]).abs() <= 1e-9 * mu_scale,
                "{what}: doublet of panel {p} mode {k}: {} vs {}",
                x[k],
                y[k]
            );
        }
    }
    assert_eq!(a.free_edges, b.free_edges);
}

fn surface_mesh(canopy: &InflatedCanopy, gored: &GoredCanopy, elements: usize) -> Mesh {
    let nodes = canopy.meridian(elements, Spacing::Uniform).unwrap().nodes;
    let s = gored.surface(&nodes).unwrap();
    Mesh::new(s.vertices, &s.panels).unwrap()
}

fn hemisphere_canopy(vent_ratio: f64) -> InflatedCanopy {
    InflatedCanopy {
        nominal_diameter_m: 2.0,
        dp_over_d0: 1.0,
        height_ratio: 1.0,
        vent_ratio,
    }
}

/// The vented cap of these tests (sphere radius 1, half-angle 1.2, vent at polar angle 0.2),
/// moved to have its sphere's centre at the origin.
fn vented_cap() -> Mesh {
    generate::spherical_cap(1.0, 1.2, 0.2f64.sin(), 8, 24, false)
        .unwrap()
        .translated(DVec3::new(1.2f64.cos(), 0.0, 0.0))
}

#[test]
fn circulant_equals_dense_on_a_vented_cap_for_several_orders() {
    let mesh = vented_cap();
    // An off-axis reference point: the moment normals still live in harmonics 0 and +-1.
    let p = DVec3::new(0.4, -0.1, 0.3);
    let d = dense(&mesh, p);
    for n in [2, 3, 6, 24] {
        assert_same(&sym(&mesh, n, p), &d, &format!("cap, N = {n}"));
    }
    assert_eq!(
        detect_order(&mesh, DVec3::ZERO, DVec3::X, 48),
        Some(24),
        "largest order"
    );
}

/// The axis need not be x: the same cap turned to an oblique axis through an offset point.
#[test]
fn circulant_equals_dense_about_an_oblique_axis() {
    // Sphere centre at the origin (the rim plane is x = cos 1).
    let base = generate::spherical_cap(1.0, 1.0, 0.0, 6, 18, false)
        .unwrap()
        .translated(DVec3::new(1.0f64.cos(), 0.0, 0.0));
    let u = DVec3::new(0.3, -0.5, 0.8).normalize();
    // An orthonormal frame (u, e1, e2) taking x to u.
    let e1 = u.cross(DVec3::Z).normalize();
    let e2 = u.cross(e1);
    let origin = DVec3::new(0.2, 0.7, -0.4);
    let vertices = base
        .vertices
        .iter()
        .map(|v| origin + u * v.x + e1 * v.y + e2 * v.z)
        .collect();
    let faces: Vec<Vec<usize>> = base
        .panels
        .iter()
        .map(|p| p.node_slice().to_vec())
        .collect();
    let mesh = Mesh::new(vertices, &faces).unwrap();
    let p = DVec3::new(0.1, 0.2, 0.3);
    let d = dense(&mesh, p);
    let s = solve_open_symmetric(
        &mesh,
        1.0,
        p,
        EdgeTreatment::default(),
        &CyclicSymmetry {
            order: 9,
            origin,
            axis: 2.0 * u,
            tolerance: 1e-7,
        },
        None,
    )
    .unwrap();
    assert_same(&s, &d, "oblique axis");
}

#[test]
fn circulant_equals_dense_on_gored_canopies() {
    for (vent, bulge, gores, ppg) in [(0.0, 0.4, 8, 3), (0.1, 0.0, 5, 2), (0.15, 1.0, 12, 1)] {
        let g = GoredCanopy {
            gores,
            bulge,
            panels_per_gore: ppg,
        };
        let mesh = surface_mesh(&hemisphere_canopy(vent), &g, 8);
        let p = DVec3::new(0.5, 0.0, 0.0);
        let d = dense(&mesh, p);
        let s = sym(&mesh, gores, p);
        assert_same(
            &s,
            &d,
            &format!("{gores} gores, bulge {bulge}, vent {vent}"),
        );
        // Gore panels differ across a gore: no finer rotational symmetry than the gore count
        // (except with one panel per gore, where the gore is the finest unit anyway).
        assert_eq!(
            detect_order(&mesh, DVec3::ZERO, DVec3::X, 4 * gores),
            Some(gores)
        );
    }
}

#[test]
fn rejects_meshes_without_the_symmetry() {
    let mesh = vented_cap();
    let solve = |m: &Mesh, s: CyclicSymmetry| {
        solve_open_symmetric(m, 1.0, DVec3::ZERO, EdgeTreatment::default(), &s, None)
            .unwrap_err()
            .to_string()
    };
    // 16 divides the 192 panels but 24 panels around are not 16-fold symmetric.
    let e = solve(&mesh, CyclicSymmetry::about_x(16));
    assert!(e.contains("not 16-fold symmetric"), "{e}");
    assert!(e.contains("lands on no panel"), "{e}");
    let e = solve(&mesh, CyclicSymmetry::about_x(5));
    assert!(e.contains("not a multiple of 5"), "{e}");
    let e = solve(&mesh, CyclicSymmetry::about_x(1));
    assert!(e.contains(">= 2"), "{e}");
    let e = solve(
        &mesh,
        CyclicSymmetry {
            axis: DVec3::Y,
            ..CyclicSymmetry::about_x(6)
        },
    );
    assert!(e.contains("not 6-fold symmetric"), "{e}");
    // One vertex moved by 1e-4: panel centroids no longer match.
    let mut vertices = mesh.vertices.clone();
    vertices[30] += DVec3::new(0.0, 1e-4, 0.0);
    let faces: Vec<Vec<usize>> = mesh
        .panels
        .iter()
        .map(|p| p.node_slice().to_vec())
        .collect();
    let bent = Mesh::new(vertices, &faces).unwrap();
    let e = solve(&bent, CyclicSymmetry::about_x(6));
    assert!(e.contains("not 6-fold symmetric"), "{e}");
    assert!(sector_ordering(&mesh, &CyclicSymmetry::about_x(6)).is_ok());
    // Memory refusal, as the dense solver.
    let e = solve_open_symmetric(
        &mesh,
        1.0,
        DVec3::ZERO,
        EdgeTreatment::default(),
        &CyclicSymmetry::about_x(6),
        Some(1000),
    )
    .unwrap_err();
    assert!(e.to_string().contains("available"), "{e}");
    // Bad density.
    let e = solve_open_symmetric(
        &mesh,
        -1.0,
        DVec3::ZERO,
        EdgeTreatment::default(),
        &CyclicSymmetry::about_x(6),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("density"), "{e}");
}

/// Observed order (bisection on the non-constant-ratio form) and Richardson extrapolation from
/// the two finest levels: the crate's [`paramass_bem::convergence`] helpers. No observed order
/// (non-monotone levels, no root in the bracket) gives NaN, which fails the callers' range check
/// with the case named.
fn observed_order(h: [f64; 3], f: [f64; 3]) -> f64 {
    paramass_bem::convergence::observed_order_scalar(h, f).unwrap_or(f64::NAN)
}

fn richardson(h: [f64; 3], f: [f64; 3], p: f64) -> f64 {
    paramass_bem::convergence::richardson_scalar(f[1], f[2], h[1], h[2], p)
}

fn axisym_hemisphere() -> AddedMass {
    // Apex at x = +1 here and in the 3D mesh (rim in x = 0): the reference point is the apex in
    // both. (About the sphere centre the rotary entries vanish: r x n = 0 on a sphere.)
    let m = Meridian::spherical_cap(1.0, 0.5 * PI, 0.0, 64, Spacing::EDGE).unwrap();
    axisym::solve(
        &m,
        &AxisymOptions {
            density: 1.0,
            reference_x: 1.0,
        },
    )
    .unwrap()
    .matrix
}

fn cap(nr: usize) -> AddedMass {
    let mesh = generate::spherical_cap(1.0, 0.5 * PI, 0.0, nr, 3 * nr, false).unwrap();
    sym(&mesh, 3 * nr, DVec3::X).added_mass
}

fn disk(nr: usize) -> AddedMass {
    let mesh = generate::disk(1.0, nr, 3 * nr, false).unwrap();
    sym(&mesh, 3 * nr, DVec3::ZERO).added_mass
}

#[test]
fn disk_and_hemisphere_on_a_3000_panel_mesh_within_one_percent() {
    let d = disk(32); // 3072 panels
    for (i, exact) in [(1, 8.0 / 3.0), (5, 16.0 / 45.0), (6, 16.0 / 45.0)] {
        let e = d.get(i, i) / exact - 1.0;
        assert!(
            e.abs() < 0.01,
            "disk lambda{i}{i}: {} ({e:+.4})",
            d.get(i, i)
        );
    }
    let oracle = axisym_hemisphere();
    // The axisymmetric oracle itself: lambda22 of the hemispherical shell.
    assert!((oracle.get(2, 2) - 1.69695693).abs() < 2e-5, "{oracle:?}");
    // and lambda11 against the spherical-bowl closed form (pi + 4/3) rho a^3.
    assert!(
        (oracle.get(1, 1) / (PI + 4.0 / 3.0) - 1.0).abs() < 1e-5,
        "{oracle:?}"
    );
    let c = cap(32); // 3072 panels
    for i in [1, 2, 3, 5, 6] {
        let e = c.get(i, i) / oracle.get(i, i) - 1.0;
        assert!(
            e.abs() < 0.01,
            "hemisphere lambda{i}{i}: {} vs {} ({e:+.4})",
            c.get(i, i),
            oracle.get(i, i)
        );
    }
    let e26 = c.get(2, 6) / oracle.get(2, 6) - 1.0;
    assert!(e26.abs() < 0.01, "lambda26 {e26}");
}

#[test]
fn hemisphere_and_disk_richardson_agree_with_the_oracles() {
    let levels = [24usize, 48, 96];
    let h = levels.map(|n| 1.0 / n as f64);
    let oracle = axisym_hemisphere();
    let caps = levels.map(cap);
    let disks = levels.map(disk);
    let cases = [
        (
            "hemisphere l11",
            caps.map(|m| m.get(1, 1)),
            oracle.get(1, 1),
        ),
        (
            "hemisphere l22",
            caps.map(|m| m.get(2, 2)),
            oracle.get(2, 2),
        ),
        (
            "hemisphere l55",
            caps.map(|m| m.get(5, 5)),
            oracle.get(5, 5),
        ),
        (
            "hemisphere l26",
            caps.map(|m| m.get(2, 6)),
            oracle.get(2, 6),
        ),
    ];
    for (name, f, exact) in cases {
        let p = observed_order(h, f);
        let rich = richardson(h, f, p);
        let err = rich / exact - 1.0;
        assert!(
            (1.0..4.0).contains(&p) && err.abs() < 2e-3,
            "{name}: levels {f:?}, order {p:.2}, Richardson {rich} vs {exact} ({:+.3} %)",
            100.0 * err
        );
    }
    // The inset disk does not converge monotonically (the inset cancels the leading edge error
    // and leaves terms of both signs), so no Richardson there; the finest level is within 0.05 %.
    for (i, exact) in [(1, 8.0 / 3.0), (5, 16.0 / 45.0)] {
        let e = disks[2].get(i, i) / exact - 1.0;
        assert!(e.abs() < 5e-4, "disk lambda{i}{i} at 96 rings: {e:+.5}");
    }
}

/// Gored canopies tend to the round canopy: flat gores (bulge 0) lose added mass like the
/// chord deficit `1 - cos(pi / N) ~ (pi / N)^2 / 2`, the round bulge removes most of it, and
/// the many-gore limit is the axisymmetric value of the same meridian.
#[test]
fn gored_canopy_tends_to_the_round_canopy() {
    let canopy = hemisphere_canopy(0.0);
    let elements = 24;
    let apex = DVec3::new(canopy.height(), 0.0, 0.0);
    let cm = canopy.meridian(64, Spacing::EDGE).unwrap();
    let oracle = axisym::solve(
        &Meridian::with_midpoints(&cm.nodes, &cm.midpoints).unwrap(),
        &AxisymOptions {
            density: 1.0,
            reference_x: apex.x,
        },
    )
    .unwrap()
    .matrix;
    let nodes = canopy.meridian(elements, Spacing::Uniform).unwrap().nodes;
    let mut flat_deficit = Vec::new();
    for gores in [8usize, 16, 32] {
        let ppg = 4;
        let solve = |bulge: f64| {
            let g = GoredCanopy {
                gores,
                bulge,
                panels_per_gore: ppg,
            };
            sym(&surface_mesh(&canopy, &g, elements), gores, apex).added_mass
        };
        let half = PI / gores as f64;
        let flat = solve(0.0);
        let round = solve((1.0 - half.cos()) / half.sin());
        let rev = generate::revolve(&nodes, gores * ppg).unwrap();
        let rev = sym(&rev, gores * ppg, apex).added_mass;
        eprintln!(
            "{gores} gores: flat {:?} round {:?} revolved {:?} oracle {:?}",
            [flat.get(1, 1), flat.get(2, 2), flat.get(5, 5)],
            [round.get(1, 1), round.get(2, 2), round.get(5, 5)],
            [rev.get(1, 1), rev.get(2, 2), rev.get(5, 5)],
            [oracle.get(1, 1), oracle.get(2, 2), oracle.get(5, 5)]
        );
        let df = 1.0 - flat.get(1, 1) / rev.get(1, 1);
        let dr = 1.0 - round.get(1, 1) / rev.get(1, 1);
        assert!(df > 0.0, "{gores} gores: flat gores must carry less: {df}");
        assert!(
            dr.abs() < 0.2 * df,
            "{gores} gores: round bulge {dr} vs flat {df}"
        );
        flat_deficit.push(df);
        if gores == 32 {
            for i in [1, 2, 5, 6] {
                let e = round.get(i, i) / oracle.get(i, i) - 1.0;
                assert!(e.abs() < 0.01, "32 round gores lambda{i}{i}: {e:+.4}");
            }
        }
    }
    for w in flat_deficit.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.0..5.5).contains(&ratio),
            "flat-gore deficit should fall like 1/N^2: {flat_deficit:?}"
        );
    }
}

/// Probe (not a check): prints the numbers for OPEN_SHELL.md.
#[test]
#[ignore]
fn probe_numbers() {
    let o = axisym_hemisphere();
    eprintln!(
        "axisym hemisphere l11 {} l22 {} l55 {} l26 {}; pi + 4/3 = {}",
        o.get(1, 1),
        o.get(2, 2),
        o.get(5, 5),
        o.get(2, 6),
        PI + 4.0 / 3.0
    );
    for nr in [24, 32, 48, 64, 96] {
        let c = cap(nr);
        let d = disk(nr);
        eprintln!(
            "nr {nr} panels {}: cap l11 {:.6} l22 {:.6} l55 {:.6} l26 {:.6} | disk l11 {:.6} l55 {:.6}",
            3 * nr * nr,
            c.get(1, 1),
            c.get(2, 2),
            c.get(5, 5),
            c.get(2, 6),
            d.get(1, 1),
            d.get(5, 5)
        );
    }
}

/// Issue 8 item 3: a gored canopy written as binary STL (single precision, each quad split into
/// two triangles) and read back has its 20-fold symmetry found by `paramass_bem::solve`
/// without being told, its triangles paired back into the quadrilaterals they were split from
/// (`mesh::recombine`), and the block-circulant result equals the dense solve of the original
/// quadrilateral mesh (to the single precision of the file).
#[test]
fn symmetry_of_a_gored_canopy_stl_is_detected_and_used() {
    use paramass_bem::mesh::io::{parse_mesh, write_stl_binary, Format};
    use paramass_bem::{solve, Body, FormulationChoice, SolveOptions, SymmetryChoice};
    let canopy = InflatedCanopy {
        nominal_diameter_m: 2.0,
        dp_over_d0: 0.7,
        height_ratio: 0.8,
        vent_ratio: 0.05,
    };
    let gored = GoredCanopy {
        gores: 20,
        bulge: 0.3,
        panels_per_gore: 2,
    };
    let mesh = surface_mesh(&canopy, &gored, 8);
    let stl = parse_mesh(&write_stl_binary(&mesh), Format::Stl, "canopy.stl").unwrap();
    assert_eq!(stl.len(), 2 * mesh.len());
    let stl_panels = stl.len();
    let body = Body::Mesh(stl);
    // Constant doublets asked for: a mesh this small would otherwise go to the dense Galerkin
    // sheet, which does not use the symmetry.
    let constant = SolveOptions {
        formulation: FormulationChoice::OpenConstant,
        ..Default::default()
    };
    let auto = solve(&body, &constant).unwrap();
    let sym = auto.symmetry.expect("symmetry detected");
    assert_eq!(sym.order, 20);
    assert!(sym.detected);
    assert!((DVec3::from(sym.axis).cross(DVec3::X)).length() < 1e-9);
    assert!(
        auto.warnings
            .iter()
            .any(|w| w.contains("pairs of neighbouring triangles")),
        "{:?}",
        auto.warnings
    );
    assert_eq!(auto.panels, stl_panels);
    let dense = solve(
        &Body::Mesh(mesh),
        &SolveOptions {
            symmetry: SymmetryChoice::None,
            ..constant
        },
    )
    .unwrap();
    assert!(dense.symmetry.is_none());
    let scale = dense.added_mass.get(1, 1);
    for i in 1..=6 {
        for j in 1..=6 {
            let (a, b) = (auto.added_mass.get(i, j), dense.added_mass.get(i, j));
            assert!(
                (a - b).abs() < 1e-5 * scale,
                "lambda{i}{j}: circulant {a} vs dense {b}"
            );
        }
    }
}

/// The seams of the 20-gore canopy of `paramass canopy --d0 1 --gores 20 --resolution 30`
/// (about 17 degrees between gores at any resolution) are found by the Galerkin sheet's seam
/// rule and kept sharp by its faceting correction (`galerkin::sheet_creases`). Measured
/// 2026-12-16: with the seams rounded off, lambda55 changed +0.062 % from 10 800 to 23 400
/// panels (about 0.09 % error at 10 800 against its estimate of 0.068 %); with them kept sharp
/// +0.025 %, lambda11 -0.005 %, lambda22 -0.007 %.
#[test]
fn gored_canopy_seams_are_found() {
    let canopy = InflatedCanopy {
        nominal_diameter_m: 1.0,
        dp_over_d0: 0.7,
        height_ratio: 0.8,
        vent_ratio: 0.0,
    };
    let gored = GoredCanopy {
        gores: 20,
        bulge: 0.2,
        panels_per_gore: 9,
    };
    let mesh = surface_mesh(&canopy, &gored, 60);
    let c = paramass_bem::galerkin::sheet_creases(&mesh);
    // 20 seams of 60 meridian edges each; the ones at the skirt are left out, and near the apex
    // the gores are too narrow for a seam to stand out.
    println!("{c} seam edges of 1200");
    assert!((900..=1200).contains(&c), "{c}");
}
