//! The Galerkin doublet sheet (`paramass_bem::galerkin`) on the mesh families of
//! `paramass_bem::mesh::families` against independent oracles: the disk (Lamb: `8/3 rho a^3`,
//! `16/45 rho a^5`), the elliptic disk (`(4/3) pi rho a b^2 / E(e)`, Lamb's ellipsoid formulas
//! in the thin limit) and spherical caps (the axisymmetric Galerkin sheet on 64 graded
//! elements). Cheap cases by default (a few hundred panels); the full study at about 3000
//! panels is `#[ignore]`d (`cargo test -p paramass-bem --release --test galerkin_sheet --
//! --ignored`).

use glam::DVec3;
use paramass_bem::galerkin::{self, solve_galerkin, Basis, GalerkinOptions};
use paramass_bem::mesh::families::{exact_diagonal, sheet_mesh, sheets, Family, Sheet};
use paramass_bem::{solve, Body, Method, SolveOptions};

/// Largest relative error over the nonzero diagonal entries.
fn worst(m: &[[f64; 6]; 6], exact: &[f64; 6]) -> (f64, usize) {
    let mut w = (0.0, 0);
    for i in 0..6 {
        if exact[i].abs() > 1e-9 {
            let e = (m[i][i] / exact[i] - 1.0).abs();
            if e > w.0 {
                w = (e, i);
            }
        }
    }
    w
}

fn galerkin(sheet: Sheet, family: Family, panels: usize) -> [[f64; 6]; 6] {
    let mesh = sheet_mesh(sheet, family, panels, 11).unwrap();
    solve_galerkin(&mesh, 1.0, DVec3::ZERO, &GalerkinOptions::default(), None)
        .unwrap()
        .added_mass
        .m
}

/// Disk meshed four ways (structured quads, structured triangles, Delaunay, a clipped
/// Cartesian grid with rim slivers) at about 400 panels: every nonzero diagonal entry within
/// 0.25 % (measured at about 800 panels: at most 0.11 %; the constant-doublet solver is 0.3 %
/// to 4.3 % off on the same meshes).
#[test]
fn disk_on_four_families() {
    let exact = exact_diagonal(Sheet::Disk { a: 1.0 });
    for f in [
        Family::QuadUniform,
        Family::TriUniform,
        Family::Delaunay,
        Family::CartesianSnapped,
    ] {
        let m = galerkin(Sheet::Disk { a: 1.0 }, f, 400);
        let (e, i) = worst(&m, &exact);
        assert!(
            e < 2.5e-3,
            "{}: entry {} off by {:.3} %",
            f.name(),
            i + 1,
            100.0 * e
        );
        // the entries that vanish for a flat disk about its centre
        for k in [1, 2, 3] {
            assert!(
                m[k][k].abs() < 1e-9,
                "{}: lambda{k}{k} = {}",
                f.name(),
                m[k][k]
            );
        }
    }
}

/// The 4:1 elliptic disk on a graded Delaunay mesh: broadside and both rotations within 0.3 %.
#[test]
fn elliptic_disk_4_to_1() {
    let sheet = Sheet::Ellipse { a: 1.0, b: 0.25 };
    let m = galerkin(sheet, Family::DelaunayGraded, 500);
    let (e, i) = worst(&m, &exact_diagonal(sheet));
    assert!(e < 3e-3, "entry {} off by {:.3} %", i + 1, 100.0 * e);
}

/// A 90-degree spherical cap (Delaunay) against the axisymmetric oracle: within 0.8 % at 500
/// panels (the faceting of the curved sheet is most of it; it falls like h^2).
#[test]
fn cap_against_the_axisymmetric_path() {
    let sheet = Sheet::Cap {
        r: 1.0,
        alpha: std::f64::consts::PI / 4.0,
    };
    let m = galerkin(sheet, Family::Delaunay, 500);
    let (e, i) = worst(&m, &exact_diagonal(sheet));
    assert!(e < 8e-3, "entry {} off by {:.3} %", i + 1, 100.0 * e);
}

/// The linear space (zero on the rim) is nested under subdivision, so its added mass grows
/// towards the exact value from below (the Galerkin energy bound), and the `sqrt(d)`-weighted
/// space is far closer at the same mesh.
#[test]
fn energy_bound_and_weighting() {
    let exact = 8.0 / 3.0;
    let coarse = sheet_mesh(Sheet::Disk { a: 1.0 }, Family::QuadUniform, 150, 1).unwrap();
    let fine = sheet_mesh(Sheet::Disk { a: 1.0 }, Family::QuadUniform, 600, 1).unwrap();
    let lin = GalerkinOptions {
        basis: Basis::Linear,
        ..Default::default()
    };
    let l_c = solve_galerkin(&coarse, 1.0, DVec3::ZERO, &lin, None).unwrap();
    let l_f = solve_galerkin(&fine, 1.0, DVec3::ZERO, &lin, None).unwrap();
    let w_c = solve_galerkin(
        &coarse,
        1.0,
        DVec3::ZERO,
        &GalerkinOptions {
            rim_correction: false,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let (a, b) = (l_c.added_mass.m[0][0], l_f.added_mass.m[0][0]);
    assert!(a < b && b < exact, "{a} {b}");
    let w = w_c.added_mass.m[0][0];
    assert!(w < exact && w > a, "{w} vs linear {a}");
    // symmetric by construction
    let m = w_c.added_mass.m;
    for i in 0..6 {
        for j in 0..6 {
            assert!((m[i][j] - m[j][i]).abs() <= 1e-12 * m[0][0]);
        }
    }
}

/// `paramass_bem::solve` sends an open user mesh without symmetry to the Galerkin sheet, and
/// moves the result to the reference point exactly.
#[test]
fn the_entry_point_uses_the_galerkin_sheet() {
    let mesh = sheet_mesh(Sheet::Disk { a: 1.0 }, Family::Delaunay, 300, 3).unwrap();
    let p = DVec3::new(0.3, -0.2, 0.1);
    let sol = solve(
        &Body::Mesh(mesh.clone()),
        &SolveOptions {
            reference_point: p,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(sol.method, Method::OpenGalerkin);
    let about_centre = solve_galerkin(&mesh, 1.0, DVec3::ZERO, &GalerkinOptions::default(), None)
        .unwrap()
        .added_mass
        .transfer(p);
    for i in 0..6 {
        for j in 0..6 {
            assert!(
                (sol.added_mass.m[i][j] - about_centre.m[i][j]).abs()
                    <= 1e-9 * about_centre.m[0][0].abs().max(1.0),
                "{i} {j}"
            );
        }
    }
}

/// Every sheet on every family at about 3000 panels: every nonzero diagonal entry within 0.5 %
/// of the exact value. Heavy (66 solves, several minutes): run with `--ignored`.
#[test]
#[ignore]
fn every_family_at_3000_panels() {
    let mut failures = Vec::new();
    for (name, sheet) in sheets() {
        let exact = exact_diagonal(sheet);
        for f in Family::ALL {
            let m = galerkin(sheet, f, 3000);
            let (e, i) = worst(&m, &exact);
            println!(
                "{name} {}: worst {:.3} % (entry {})",
                f.name(),
                100.0 * e,
                i + 1
            );
            if e > 5e-3 {
                failures.push(format!("{name} {}: {:.3} %", f.name(), 100.0 * e));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The error estimate (`galerkin::error_estimate`, the floor plus shares of the rim and
/// faceting corrections) against the exact values on uniform and graded triangle meshes of
/// the disk, the 2:1 elliptic disk and the 120-degree cap at about 500 panels: every nonzero
/// diagonal entry is covered, and where the true error is above 0.05 % the estimate is at most
/// 5x it. The shares were not fitted to these meshes, but 500 panels is one of the survey
/// counts of OPEN_SHELL.md. At about 400 panels (not in the survey) the same meshes are
/// covered too, yet the graded Delaunay caps overshoot lambda22 and lambda33 by 6.1-6.5x
/// (true 0.053-0.058 %), so the 5x bound is not general; the 4:1 elliptic disk on structured
/// triangles is a known miss (0.4-0.9 % true, 0.15 % estimated) and is not tested.
#[test]
fn error_estimate_covers_the_true_error() {
    let cap = Sheet::Cap {
        r: 1.0,
        alpha: std::f64::consts::PI / 3.0,
    };
    let ellipse = Sheet::Ellipse { a: 1.0, b: 0.5 };
    let cases = [
        (Sheet::Disk { a: 1.0 }, Family::TriUniform),
        (Sheet::Disk { a: 1.0 }, Family::DelaunayGraded),
        (ellipse, Family::TriGraded),
        (ellipse, Family::Delaunay),
        (cap, Family::TriUniform),
        (cap, Family::DelaunayGraded),
    ];
    let mut failures = Vec::new();
    for (sheet, f) in cases {
        let exact = exact_diagonal(sheet);
        let mesh = sheet_mesh(sheet, f, 500, 11).unwrap();
        let s = solve_galerkin(&mesh, 1.0, DVec3::ZERO, &GalerkinOptions::default(), None).unwrap();
        let m = s.added_mass.m;
        let est = galerkin::error_estimate(&m, &s.rim.matrix, &s.faceting);
        for i in 0..6 {
            if exact[i].abs() <= 1e-9 {
                continue;
            }
            let err = (m[i][i] / exact[i] - 1.0).abs();
            let line = format!(
                "{sheet:?} {} ({} panels) lambda{}{}: true {:.4} %, estimate {:.4} %",
                f.name(),
                mesh.len(),
                i + 1,
                i + 1,
                100.0 * err,
                100.0 * est[i]
            );
            println!("{line}");
            if est[i] < err || (err > 5e-4 && est[i] > 5.0 * err) {
                failures.push(line);
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The warnings name what lies outside the meshes the error estimate was measured on: none for
/// a 500-panel Delaunay disk (inside the survey), a coarse free edge for a 40-panel one (its
/// mean free-edge segment is several times the surveyed 0.124 sqrt(area)), and each measure by
/// name when it is out of range.
#[test]
fn mesh_warnings_name_what_is_outside_the_survey() {
    let warn = |panels: usize| {
        let mesh = sheet_mesh(Sheet::Disk { a: 1.0 }, Family::Delaunay, panels, 3).unwrap();
        solve(&Body::Mesh(mesh), &SolveOptions::default())
            .unwrap()
            .warnings
    };
    assert!(warn(500).is_empty(), "{:?}", warn(500));
    let coarse = warn(40);
    assert!(
        coarse.len() == 1 && coarse[0].starts_with("coarse free edge"),
        "{coarse:?}"
    );
    let bad = galerkin::MeshMeasures {
        facet: 0.05,
        edge_h: 0.05,
        edge_grading: 30.0,
        min_angle_deg: 0.1,
        crease_edges: 12,
    };
    let w = galerkin::measure_warnings(&bad);
    assert_eq!(w.len(), 4, "{w:?}");
    assert!(w[0].starts_with("slivers: the smallest triangle angle is 0.10 deg"));
    assert!(w[1].starts_with("badly graded free edge"));
    assert!(w[2].starts_with("creased sheet: 12 interior edges"));
    assert!(w[3].starts_with("coarsely faceted sheet"));
    assert!(galerkin::measure_warnings(&galerkin::SURVEYED).is_empty());
}

/// The seam rule of the faceting correction (`galerkin::sheet_creases`) marks no edge of a
/// smooth sheet: none on the 66 survey meshes (6 sheets x 11 families) at about 500 and 1000
/// panels (also none at 3000, measured 2026-12-16 with the `shell_families` example), so the
/// survey's results are those of the plain quadric normals. A sheet folded along a line is found.
#[test]
fn smooth_survey_sheets_have_no_seams_and_a_folded_one_has() {
    for target in [500, 1000] {
        for (name, sheet) in sheets() {
            for family in Family::ALL {
                let mesh = sheet_mesh(sheet, family, target, 11).unwrap();
                let c = galerkin::sheet_creases(&mesh);
                assert_eq!(c, 0, "{name} {family:?} {target}: {c} seams");
            }
        }
    }
    // A square sheet folded by 20 degrees along y = 0 (a seam of the kind of a gored canopy's),
    // 20 x 20 quadrilaterals: its 20 interior fold edges, less the one at each free edge end.
    let n = 20usize;
    let fold = 20f64.to_radians() / 2.0;
    let mut v = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let y = -1.0 + 2.0 * i as f64 / n as f64;
            let z = -1.0 + 2.0 * j as f64 / n as f64;
            v.push(DVec3::new(y.abs() * fold.tan(), y, z));
        }
    }
    let mut f = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let a = i * (n + 1) + j;
            f.push(vec![a, a + n + 1, a + n + 2, a + 1]);
        }
    }
    let mesh = paramass_bem::Mesh::new(v, &f).unwrap();
    let c = galerkin::sheet_creases(&mesh);
    assert!((n - 4..=n).contains(&c), "{c} fold edges found");
}
