//! The corrected direct method in the harmonics of a cyclic symmetry
//! (`formulation::cyclic`) against the dense corrected direct solve of the same mesh (its
//! matrix entry by entry, its right-hand sides, its defect residuals, its result, corrections
//! and error estimate) and against closed forms: the sphere, `(2/3) pi rho a^3` in translation,
//! and the prolate spheroid (Lamb, *Hydrodynamics*, 6th ed., art. 373: `k = alpha / (2 - alpha)`
//! with the closed-form `alpha_0`, `beta_0` of the eccentricity). The rotations `Q_g` are built
//! here with glam's `DMat3::from_axis_angle`, not the library's.

use glam::{DMat3, DVec3};
use paramass_bem::formulation::cyclic::{representative_rows, solve_closed_cyclic};
use paramass_bem::formulation::defect::{defect, defect_rows};
use paramass_bem::formulation::{self, direct_system, solve_closed, Corrections, Solution};
use paramass_bem::mesh::generate::{ellipsoid_latlong, sphere_latlong, Axis};
use paramass_bem::problem::{self, Body, SolveOptions, SymmetryChoice};
use paramass_bem::symmetry::{detect_cyclic, CyclicSymmetry};
use paramass_bem::{Mesh, Options, SolverChoice};
use std::f64::consts::PI;

/// `Q_g v`, `Q_g = diag(R_g, R_g)`, `R_g` the rotation by `2 pi g / N` about the axis.
fn q(sym: &CyclicSymmetry, g: usize, v: &[f64; 6]) -> [f64; 6] {
    let r = DMat3::from_axis_angle(sym.axis.normalize(), 2.0 * PI * g as f64 / sym.order as f64);
    let t = r * DVec3::new(v[0], v[1], v[2]);
    let o = r * DVec3::new(v[3], v[4], v[5]);
    [t.x, t.y, t.z, o.x, o.y, o.z]
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0f64, |a, x| a.max(x.abs()))
}

/// The dense system about the axis point against the one the representative rows imply:
/// `A(sigma^g r_i, sigma^g j) = A(r_i, j)`, `b(sigma^g r_i) = Q_g b(r_i)`. Returns the largest
/// entry differences relative to the largest entries.
fn matrix_agreement(mesh: &Mesh, sym: &CyclicSymmetry) -> (f64, f64) {
    let n = mesh.len();
    let o = Options {
        reference_point: sym.origin,
        ..Default::default()
    };
    let (a, b) = direct_system(mesh, &o).unwrap();
    let rr = representative_rows(mesh, &o, sym).unwrap();
    let ord = &rr.ordering;
    let big_n = sym.order;
    // Where each panel sits: (sector, position).
    let mut place = vec![(0, 0); n];
    for (d, row) in ord.sector.iter().enumerate() {
        for (j, &p) in row.iter().enumerate() {
            place[p] = (d, j);
        }
    }
    let (mut da, mut db) = (0.0f64, 0.0f64);
    for g in 0..big_n {
        for (i, rep_row) in rr.rows.iter().enumerate() {
            let p = ord.sector[g][i];
            for (j, &v) in rep_row.iter().enumerate() {
                let (d, jj) = place[j];
                let image = ord.sector[(d + g) % big_n][jj];
                da = da.max((a[p * n + image] - v).abs());
            }
            let qb = q(sym, g, &rr.rhs[i]);
            for k in 0..6 {
                db = db.max((b[p][k] - qb[k]).abs());
            }
        }
    }
    let big_a = max_abs(a.iter().copied());
    let big_b = max_abs(b.iter().flatten().copied());
    (da / big_a, db / big_b)
}

/// The dense defect of the potentials `phi` (about the axis point) against the one implied by
/// its representative rows, relative to the largest residual.
fn defect_agreement(mesh: &Mesh, sym: &CyclicSymmetry, phi: &[[f64; 6]]) -> f64 {
    let ord = paramass_bem::symmetry::sector_ordering(mesh, sym).unwrap();
    let ff = paramass_bem::kernel::FarField::default();
    let all = defect(mesh, phi, sym.origin, &ff);
    let reps = defect_rows(mesh, phi, &ord.sector[0], sym.origin, &ff);
    let mut worst = 0.0f64;
    for (g, row) in ord.sector.iter().enumerate() {
        for (i, &p) in row.iter().enumerate() {
            let qr = q(sym, g, &reps[i]);
            for k in 0..6 {
                worst = worst.max((all[p][k] - qr[k]).abs());
            }
        }
    }
    worst / max_abs(all.iter().flatten().copied())
}

fn rel6(a: &[[f64; 6]; 6], b: &[[f64; 6]; 6]) -> f64 {
    let big = max_abs(b.iter().flatten().copied());
    max_abs(
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| x - y),
    ) / big
}

fn estimate(s: &Solution, mesh: &Mesh) -> [f64; 6] {
    let c = s.corrections.unwrap();
    formulation::error_estimate(
        &s.added_mass.m,
        c.gap_fraction,
        &c.crease_fraction,
        (mesh.area() / (4.0 * PI)).sqrt(),
    )
}

/// Everything of the cyclic solve against the dense one; returns both solutions and prints
/// the agreement.
fn against_dense(mesh: &Mesh, order: usize, x_ref: DVec3, rho: f64) -> (Solution, Solution) {
    let sym = detect_cyclic(mesh, 1e-5, 720).expect("a cyclic symmetry");
    assert_eq!(sym.order, order);
    let (da, db) = matrix_agreement(mesh, &sym);
    println!(
        "{} panels, N = {order}: matrix entries {da:.2e}, right-hand sides {db:.2e} of the largest",
        mesh.len()
    );
    assert!(da < 1e-8, "matrix {da:e}");
    assert!(db < 1e-8, "rhs {db:e}");
    let o = Options {
        rho,
        reference_point: x_ref,
        solver: SolverChoice::Lu,
        ..Default::default()
    };
    let dense = solve_closed(mesh, &o).unwrap();
    let cyc = solve_closed_cyclic(mesh, &o, &sym).unwrap();
    let (c, d): (Corrections, Corrections) = (cyc.corrections.unwrap(), dense.corrections.unwrap());
    let dm = rel6(&cyc.added_mass.m, &dense.added_mass.m);
    let du = rel6(&c.uncorrected, &d.uncorrected);
    // The corrections relative to the largest matrix entry.
    let big = max_abs(dense.added_mass.m.iter().flatten().copied());
    let dd = max_abs(
        c.discretisation
            .iter()
            .flatten()
            .zip(d.discretisation.iter().flatten())
            .map(|(x, y)| x - y),
    ) / big;
    let df = max_abs(
        c.faceting
            .iter()
            .flatten()
            .zip(d.faceting.iter().flatten())
            .map(|(x, y)| x - y),
    ) / big;
    let (ec, ed) = (estimate(&cyc, mesh), estimate(&dense, mesh));
    let de = max_abs(ec.iter().zip(&ed).map(|(x, y)| x - y));
    let big_phi = max_abs(dense.potential.iter().flatten().copied());
    let dphi = max_abs(
        cyc.potential
            .iter()
            .flatten()
            .zip(dense.potential.iter().flatten())
            .map(|(x, y)| x - y),
    ) / big_phi;
    println!(
        "  added mass {dm:.2e}, uncorrected {du:.2e}, discretisation {dd:.2e}, faceting {df:.2e} \
         (of the largest entry), potentials {dphi:.2e}, estimate {de:.2e} (absolute)"
    );
    println!("  estimate {:?}", ec.map(|x| format!("{x:.3e}")));
    assert!(dm < 1e-9, "added mass {dm:e}");
    assert!(du < 1e-9 && dd < 1e-9 && df < 1e-9, "{du:e} {dd:e} {df:e}");
    assert!(dphi < 1e-9, "potentials {dphi:e}");
    assert!(de < 1e-9, "estimate {de:e}");
    assert!((c.gap_fraction - d.gap_fraction).abs() < 1e-12 * d.gap_fraction.abs().max(1e-300));
    assert!((c.gap_volume - d.gap_volume).abs() < 1e-12);
    assert!((c.max_turn.0 - d.max_turn.0).abs() < 1e-12);
    assert_eq!(c.crease_edges, d.crease_edges);
    assert!(
        max_abs(
            c.crease_fraction
                .iter()
                .zip(&d.crease_fraction)
                .map(|(x, y)| x - y)
        ) < 1e-12
    );
    assert_eq!(cyc.normal_velocity.len(), mesh.len());
    // The defect of the (symmetric) corrected potentials about the axis point.
    let mut phi = dense.potential.clone();
    paramass_bem::added_mass::transfer_modes(&mut phi, sym.origin - x_ref);
    let dr = defect_agreement(mesh, &sym, &phi);
    println!("  defect residuals {dr:.2e} of the largest");
    assert!(dr < 1e-8, "defect {dr:e}");
    (cyc, dense)
}

/// The sphere's translations against `(2/3) pi rho a^3` within the error estimate.
fn sphere_exact(s: &Solution, mesh: &Mesh, rho: f64) {
    let exact = 2.0 / 3.0 * PI * rho;
    // About the centre: the matrix moved back from the reference point.
    let m = s.added_mass.transfer(-s.reference_point);
    let e = estimate(s, mesh);
    for (i, &ei) in e.iter().enumerate().take(3) {
        let err = (m.m[i][i] / exact - 1.0).abs();
        println!(
            "  lambda{0}{0} error {err:.2e}, estimated {1:.2e}",
            i + 1,
            ei
        );
        assert!(
            err < ei,
            "lambda{0}{0}: {err:e} above the estimate {1:e}",
            i + 1,
            ei
        );
        assert!(err < 1.5e-3);
    }
}

#[test]
fn latlong_sphere_2048_equals_the_dense_solve_and_the_exact_value() {
    let mesh = sphere_latlong(1.0, 32, 64).unwrap();
    assert_eq!(mesh.len(), 2048);
    let rho = 1.225;
    let (cyc, _) = against_dense(&mesh, 64, DVec3::new(0.3, -0.2, 0.15), rho);
    sphere_exact(&cyc, &mesh, rho);
}

#[test]
fn latlong_sphere_3872_equals_the_dense_solve_and_the_exact_value() {
    let mesh = sphere_latlong(1.0, 44, 88).unwrap();
    assert_eq!(mesh.len(), 3872);
    let (cyc, _) = against_dense(&mesh, 88, DVec3::new(-0.4, 0.25, 0.6), 1000.0);
    sphere_exact(&cyc, &mesh, 1000.0);
}

#[test]
fn latlong_prolate_spheroid_equals_the_dense_solve_and_lamb() {
    // 2:1 prolate spheroid along x, 24 bands by 48 sectors (1152 panels): N = 48 about x.
    let (a, b) = (2.0f64, 1.0f64);
    let mesh = ellipsoid_latlong(DVec3::new(a, b, b), 24, 48, Axis::X).unwrap();
    let rho = 1.0;
    let (cyc, _) = against_dense(&mesh, 48, DVec3::new(0.5, 0.7, -0.3), rho);
    let e: f64 = (1.0 - b * b / (a * a)).sqrt();
    let lg = ((1.0 + e) / (1.0 - e)).ln();
    let alpha0 = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * lg - e);
    let beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e.powi(3)) * lg;
    let v = 4.0 / 3.0 * PI * a * b * b;
    let exact = [
        alpha0 / (2.0 - alpha0) * rho * v,
        beta0 / (2.0 - beta0) * rho * v,
        beta0 / (2.0 - beta0) * rho * v,
    ];
    let m = cyc.added_mass.transfer(-cyc.reference_point);
    let est = estimate(&cyc, &mesh);
    for i in 0..3 {
        let err = (m.m[i][i] / exact[i] - 1.0).abs();
        println!(
            "  lambda{0}{0} error {err:.2e}, estimated {1:.2e}",
            i + 1,
            est[i]
        );
        assert!(err < est[i] && err < 2e-3, "lambda{0}{0}: {err:e}", i + 1);
    }
}

#[test]
fn triaxial_latlong_ellipsoid_with_a_two_fold_symmetry_equals_the_dense_solve() {
    // 3:2:1: only rotations by pi keep it (harmonic 1 real, weight 1).
    let mesh = ellipsoid_latlong(DVec3::new(3.0, 2.0, 1.0), 24, 48, Axis::Z).unwrap();
    against_dense(&mesh, 2, DVec3::new(0.4, -0.3, 0.2), 1.0);
}

#[test]
fn problem_solve_routes_a_symmetric_closed_mesh_to_the_harmonics() {
    let mesh = sphere_latlong(0.5, 32, 64).unwrap();
    let body = Body::Mesh(mesh.clone());
    let x_ref = DVec3::new(0.1, 0.2, -0.05);
    let base = SolveOptions {
        density: 1000.0,
        reference_point: x_ref,
        ..Default::default()
    };
    let auto = problem::solve(&body, &base).unwrap();
    assert_eq!(auto.solver, "circulant-lu");
    let sy = auto.symmetry.expect("symmetry reported");
    assert_eq!((sy.kind, sy.order, sy.detected), ("cyclic", 64, true));
    assert!((sy.axis[2].abs() - 1.0).abs() < 1e-9, "{:?}", sy.axis);
    assert!(DVec3::from_array(sy.origin).length() < 1e-9);
    let dense = problem::solve(
        &body,
        &SolveOptions {
            symmetry: SymmetryChoice::None,
            solver: SolverChoice::Lu,
            ..base
        },
    )
    .unwrap();
    assert_eq!(dense.solver, "lu");
    assert!(dense.symmetry.is_none());
    let d = rel6(&auto.added_mass.m, &dense.added_mass.m);
    let (ea, ed) = (auto.error_estimate.unwrap(), dense.error_estimate.unwrap());
    let de = max_abs(ea.iter().zip(&ed).map(|(x, y)| x - y));
    println!("problem::solve: circulant vs dense {d:.2e}, estimates {de:.2e}");
    assert!(d < 1e-9 && de < 1e-9, "{d:e} {de:e}");
    assert_eq!(auto.warnings, dense.warnings);
    let (fa, fd) = (auto.fields.unwrap(), dense.fields.unwrap());
    let dphi = max_abs(
        fa.unknown
            .iter()
            .flatten()
            .zip(fd.unknown.iter().flatten())
            .map(|(x, y)| x - y),
    );
    let dn = max_abs(
        fa.normal_velocity
            .iter()
            .flatten()
            .zip(fd.normal_velocity.iter().flatten())
            .map(|(x, y)| x - y),
    );
    assert!(dphi < 1e-9 && dn < 1e-12, "{dphi:e} {dn:e}");
    // Given (not detected): the same.
    let given = problem::solve(
        &body,
        &SolveOptions {
            symmetry: SymmetryChoice::Cyclic(CyclicSymmetry {
                order: 32,
                origin: DVec3::ZERO,
                axis: DVec3::Z,
                tolerance: 1e-7,
            }),
            ..base
        },
    )
    .unwrap();
    assert_eq!(given.solver, "circulant-lu");
    let sg = given.symmetry.unwrap();
    assert_eq!((sg.order, sg.detected), (32, false));
    assert!(rel6(&given.added_mass.m, &dense.added_mass.m) < 1e-9);
    // The source method stays dense.
    let src = problem::solve(
        &body,
        &SolveOptions {
            formulation: problem::FormulationChoice::ClosedSource,
            ..base
        },
    )
    .unwrap();
    assert!(src.symmetry.is_none() && src.solver != "circulant-lu");
}

#[test]
fn a_closed_mesh_without_symmetry_goes_to_the_dense_solve() {
    let mut mesh = sphere_latlong(1.0, 12, 24).unwrap();
    // One vertex off the sphere breaks every rotation.
    mesh = {
        let mut v = mesh.vertices.clone();
        v[5] *= 1.01;
        let faces: Vec<Vec<usize>> = mesh
            .panels
            .iter()
            .map(|p| p.node_slice().to_vec())
            .collect();
        Mesh::new(v, &faces).unwrap()
    };
    assert!(detect_cyclic(&mesh, 1e-5, 720).is_none());
    let body = Body::Mesh(mesh.clone());
    let s = problem::solve(&body, &SolveOptions::default()).unwrap();
    assert!(s.symmetry.is_none());
    assert_eq!(s.solver, "lu");
    // A symmetry given for it is an error, not a silently wrong result.
    let e = problem::solve(
        &body,
        &SolveOptions {
            symmetry: SymmetryChoice::Cyclic(CyclicSymmetry {
                order: 24,
                origin: DVec3::ZERO,
                axis: DVec3::Z,
                tolerance: 1e-7,
            }),
            ..Default::default()
        },
    );
    assert!(
        matches!(e, Err(paramass_bem::BemError::Invalid(_))),
        "{e:?}"
    );
}

#[test]
fn two_fold_symmetric_meshes_take_the_harmonics_only_when_they_pay_off() {
    use paramass_bem::formulation::cyclic::harmonics_pay_off;
    use paramass_bem::mesh::generate::icosphere;
    // Icosahedral spheres have 2-fold axes: 980 panels (m = 490) in harmonics, equal to the
    // dense solve; 3920 (m = 1960) on the dense path, where the two reduced LU factorisations
    // would cost more than its GMRES.
    assert!(harmonics_pay_off(980, 2) && !harmonics_pay_off(3920, 2));
    assert!(harmonics_pay_off(2048, 64) && harmonics_pay_off(1_000_000, 64));
    let small = Body::Mesh(icosphere(1.0, 7).unwrap());
    let x_ref = DVec3::new(0.2, -0.1, 0.3);
    let base = SolveOptions {
        reference_point: x_ref,
        ..Default::default()
    };
    let h = problem::solve(&small, &base).unwrap();
    assert_eq!(h.solver, "circulant-lu");
    assert_eq!(h.symmetry.unwrap().order, 2);
    let d = problem::solve(
        &small,
        &SolveOptions {
            symmetry: SymmetryChoice::None,
            solver: SolverChoice::Lu,
            ..base
        },
    )
    .unwrap();
    let diff = rel6(&h.added_mass.m, &d.added_mass.m);
    println!("icosphere 980, N = 2: harmonics vs dense {diff:.2e}");
    assert!(diff < 1e-9, "{diff:e}");
    let large = problem::solve(&Body::Mesh(icosphere(1.0, 14).unwrap()), &base).unwrap();
    assert!(large.symmetry.is_none());
    assert_eq!(large.solver, "gmres");
}
