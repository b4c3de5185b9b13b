//! The Galerkin sheet in harmonics of a cyclic symmetry (`galerkin::solve_galerkin_cyclic`)
//! against the dense Galerkin solve of the same mesh: the same matrix (only the quadrature's
//! pair ordering differs), the same corrections, about any reference point.

use glam::DVec3;
use paramass_bem::galerkin::{self, solve_galerkin, solve_galerkin_cyclic, GalerkinOptions};
use paramass_bem::mesh::families::{exact_diagonal, sheet_mesh, Family, Sheet};
use paramass_bem::symmetry::detect_cyclic;
use paramass_bem::{AddedMass, Mesh};
use std::f64::consts::PI;

fn max_diag(m: &[[f64; 6]; 6]) -> f64 {
    (0..6).fold(0.0f64, |a, i| a.max(m[i][i].abs()))
}

fn max_diff(a: &[[f64; 6]; 6], b: &[[f64; 6]; 6]) -> f64 {
    let mut d = 0.0f64;
    for i in 0..6 {
        for j in 0..6 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

/// Each quadrilateral split along its corners 0-2: the generator numbers every sector alike,
/// so this split keeps the symmetry and both solvers see the same triangles (the dense one
/// would split along the shorter diagonal, which ties on such meshes).
fn split_02(m: &Mesh) -> Mesh {
    let mut faces: Vec<Vec<usize>> = Vec::new();
    for p in &m.panels {
        let v = p.node_slice();
        if v.len() == 4 {
            faces.push(vec![v[0], v[1], v[2]]);
            faces.push(vec![v[0], v[2], v[3]]);
        } else {
            faces.push(v.to_vec());
        }
    }
    Mesh::new(m.vertices.clone(), &faces).unwrap()
}

#[test]
fn cyclic_galerkin_equals_the_dense_solve() {
    let cap = Sheet::Cap {
        r: 1.0,
        alpha: PI / 3.0,
    };
    for (sheet, family, target) in [
        (cap, Family::QuadUniform, 800),
        (cap, Family::QuadCosine, 800),
        (Sheet::Disk { a: 1.0 }, Family::QuadGraded, 800),
    ] {
        let mesh = split_02(&sheet_mesh(sheet, family, target, 11).unwrap());
        let sym = detect_cyclic(&mesh, 1e-5, 720).expect("a polar mesh is cyclic");
        let o = GalerkinOptions::default();
        let p = DVec3::new(0.3, -0.2, 0.15);
        let t = std::time::Instant::now();
        let dense = solve_galerkin(&mesh, 1.0, p, &o, None).unwrap();
        let td = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let cyc = solve_galerkin_cyclic(&mesh, 1.0, p, &o, &sym, None).unwrap();
        let tc = t.elapsed().as_secs_f64();
        let (md, mc) = (&dense.added_mass.m, &cyc.added_mass.m);
        let scale = max_diag(md);
        let rel = max_diff(md, mc) / scale;
        let rel_f = max_diff(&dense.faceting, &cyc.faceting) / scale;
        let rel_r = max_diff(&dense.rim.matrix, &cyc.rim.matrix) / scale;
        let exact = exact_diagonal(sheet);
        // About the origin (the rim centre, where the exact values are).
        let about0 = |m: &[[f64; 6]; 6]| AddedMass::from_matrix(*m).transfer(-p).m;
        println!(
            "{family:?} {} panels, order {}: dense {td:.2} s, cyclic {tc:.2} s ({} unknowns); \
             max |diff| / max diag: matrix {rel:.2e}, faceting {rel_f:.2e}, rim {rel_r:.2e}; \
             lambda11 {:+.4} %",
            mesh.len(),
            sym.order,
            cyc.unknowns,
            (cyc.added_mass.transfer(-p).m[0][0] / exact[0] - 1.0) * 100.0
        );
        let (ed, ec) = (
            galerkin::error_estimate(
                &about0(md),
                &about0(&dense.rim.matrix),
                &about0(&dense.faceting),
            ),
            galerkin::error_estimate(
                &about0(mc),
                &about0(&cyc.rim.matrix),
                &about0(&cyc.faceting),
            ),
        );
        let (d0, c0) = (
            dense.added_mass.transfer(-p).m,
            cyc.added_mass.transfer(-p).m,
        );
        for i in 0..6 {
            if exact[i] > 0.0 {
                let err = (c0[i][i] / exact[i] - 1.0).abs();
                assert!(
                    err <= ec[i],
                    "mode {i}: error {err:.3e}, estimate {:.3e}",
                    ec[i]
                );
                println!(
                    "  l{}{}: dense {:+.4} %, cyclic {:+.4} % (estimate {:.4} %)",
                    i + 1,
                    i + 1,
                    (d0[i][i] / exact[i] - 1.0) * 100.0,
                    (c0[i][i] / exact[i] - 1.0) * 100.0,
                    ec[i] * 100.0
                );
            }
        }
        // The dense assembly integrates each near pair of triangles in one order (outer rule
        // on the first), the cyclic one takes the mean of both orders: they differ by the near
        // rule's asymmetry, measured 3e-5 to 1e-4 of the largest entry here (4e-7 to 5e-7 when
        // the dense assembly was made to average both orders too, which doubled its time),
        // against the estimate's floor of 5e-4.
        assert!(rel < 2e-4, "{rel}");
        assert!(rel_f < 1e-5 && rel_r < 5e-5, "{rel_f} {rel_r}");
        for i in 0..6 {
            assert!((ed[i] - ec[i]).abs() <= 1e-2 * ed[i], "{ed:?} {ec:?}");
        }
        // fields: the density at the panels
        let dmax = dense
            .doublet
            .iter()
            .flat_map(|v| v.iter())
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let ddiff = dense
            .doublet
            .iter()
            .zip(&cyc.doublet)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0f64, f64::max);
        // (the same asymmetry, locally: up to 3e-4 at the rim of the graded meshes)
        assert!(ddiff < 1e-3 * dmax, "{ddiff} {dmax}");
    }
}

/// A vented spherical cap (two free edges, the rim and the vent), generated in 3D with its
/// 96-fold symmetry and solved through `problem::solve` (the Galerkin sheet in harmonics),
/// against the axisymmetric Galerkin path on the same cap (an independent discretisation, to
/// a few 1e-6): within 0.2 % and within its own error estimate on every nonzero diagonal entry.
#[test]
fn vented_cap_in_harmonics_against_the_axisymmetric_path() {
    use paramass_bem::axisym::{self, AxisymOptions, Meridian, Spacing};
    use paramass_bem::open_shell::generate;
    use paramass_bem::problem::{solve, Body, Method, SolveOptions};
    let (a, half, vent) = (1.0, PI / 3.0, 0.25);
    let axi = axisym::solve(
        &Meridian::spherical_cap(a, half, vent, 64, Spacing::EDGE).unwrap(),
        &AxisymOptions {
            density: 1.0,
            reference_x: 0.0,
        },
    )
    .unwrap();
    let exact = [axi.l11, axi.l22, axi.l22, 0.0, axi.l55, axi.l55];
    let mesh = generate::spherical_cap(a, half, vent, 24, 96, false).unwrap();
    let s = solve(
        &Body::Mesh(mesh),
        &SolveOptions {
            density: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.method, Method::OpenGalerkin);
    assert_eq!(s.solver, "circulant-galerkin");
    let e = s.error_estimate.unwrap();
    for i in [0, 1, 2, 4, 5] {
        let err = (s.added_mass.m[i][i] / exact[i] - 1.0).abs();
        println!("mode {i}: error {err:.3e}, estimate {:.3e}", e[i]);
        assert!(err < 2e-3 && err <= e[i], "mode {i}: {err} {}", e[i]);
    }
}
