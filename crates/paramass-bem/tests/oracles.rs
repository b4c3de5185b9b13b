//! Closed-body solver against independent oracles: the sphere (exact potential
//! `phi = -(a/2) cos(theta)`, added mass `(2/3) pi rho a^3`) and Lamb's ellipsoid formulas
//! (Lamb, *Hydrodynamics*, 6th ed., arts. 114 and 373), evaluated here by numerical
//! quadrature of the alpha integrals, cross-checked against the prolate-spheroid closed form.

use glam::DVec3;
use paramass_bem::convergence::study;
use paramass_bem::mesh::generate::{ellipsoid, icosphere};
use paramass_bem::{solve_closed, AddedMass, Formulation, Options, SolverChoice};
use std::f64::consts::PI;

/// `alpha_i = a1 a2 a3 integral_0^inf dl / ((a_i^2 + l) Delta)`,
/// `Delta = sqrt((a1^2 + l)(a2^2 + l)(a3^2 + l))` (Lamb art. 114). Substitution
/// `l = s^2 (1/v^2 - 1)` with `s` the largest semi-axis maps `[0, inf)` to `(0, 1]` with a smooth
/// integrand; composite Simpson with 20000 intervals.
fn lamb_alpha(a: [f64; 3]) -> [f64; 3] {
    let s2 = a.iter().fold(0.0_f64, |m, &v| m.max(v)).powi(2);
    let nint = 20000;
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        let f = |v: f64| -> f64 {
            if v <= 0.0 {
                return 0.0;
            }
            let l = s2 * (1.0 / (v * v) - 1.0);
            let dl = 2.0 * s2 / (v * v * v);
            let delta = ((a[0] * a[0] + l) * (a[1] * a[1] + l) * (a[2] * a[2] + l)).sqrt();
            dl / ((a[i] * a[i] + l) * delta)
        };
        let hstep = 1.0 / nint as f64;
        let mut sum = f(0.0) + f(1.0);
        for k in 1..nint {
            sum += f(k as f64 * hstep) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        *o = a[0] * a[1] * a[2] * sum * hstep / 3.0;
    }
    out
}

/// Lamb's added-mass diagonal of an ellipsoid about its centre, in its axes (arts. 114, 373):
/// translation `alpha_i / (2 - alpha_i) rho V`, rotation about axis 1
/// `(rho V / 5) (a2^2 - a3^2)^2 (alpha3 - alpha2) / (2 (a2^2 - a3^2) + (a2^2 + a3^2)(alpha2 - alpha3))`
/// and cyclic permutations (zero when the two other semi-axes are equal).
fn lamb_ellipsoid(a: [f64; 3], rho: f64) -> [f64; 6] {
    let al = lamb_alpha(a);
    let v = 4.0 / 3.0 * PI * a[0] * a[1] * a[2];
    let mut d = [0.0; 6];
    for i in 0..3 {
        d[i] = al[i] / (2.0 - al[i]) * rho * v;
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let (bj, bk) = (a[j] * a[j], a[k] * a[k]);
        d[3 + i] = if (bj - bk).abs() < 1e-14 * (bj + bk) {
            0.0
        } else {
            rho * v / 5.0 * (bj - bk).powi(2) * (al[k] - al[j])
                / (2.0 * (bj - bk) + (bj + bk) * (al[j] - al[k]))
        };
    }
    d
}

#[test]
fn lamb_quadrature_matches_prolate_closed_form() {
    // docs/physics.md: prolate a/b = 2 gives k1 = 0.21002, k2 = 0.70421; closed forms in e.
    let (a, b) = (2.0_f64, 1.0_f64);
    let e: f64 = (1.0 - b * b / (a * a)).sqrt();
    let lg = ((1.0 + e) / (1.0 - e)).ln();
    let alpha0 = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * lg - e);
    let beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e.powi(3)) * lg;
    let al = lamb_alpha([a, b, b]);
    assert!((al[0] - alpha0).abs() < 1e-10, "{} {}", al[0], alpha0);
    assert!((al[1] - beta0).abs() < 1e-10);
    assert!((alpha0 / (2.0 - alpha0) - 0.21002).abs() < 1e-5);
    assert!((beta0 / (2.0 - beta0) - 0.70421).abs() < 1e-5);
    // Sphere: alpha = 2/3, k = 1/2.
    let s = lamb_alpha([1.0, 1.0, 1.0]);
    assert!((s[0] - 2.0 / 3.0).abs() < 1e-10);
}

#[test]
fn sphere_translation_rotation_and_symmetry() {
    let (a, rho) = (0.7_f64, 1.225);
    let exact = 2.0 / 3.0 * PI * rho * a.powi(3);
    let mesh = icosphere(a, 10).unwrap(); // 2000 panels
    let opts = Options {
        rho,
        ..Default::default()
    };
    let s = solve_closed(&mesh, &opts).unwrap();
    let m = s.added_mass;
    for i in 1..=3 {
        // Single level: the inscribed polyhedron's faceting dominates (about -0.33 %).
        assert!(
            (m.get(i, i) / exact - 1.0).abs() < 5e-3,
            "{}",
            m.get(i, i) / exact
        );
    }
    let scale = exact * a * a;
    for i in 4..=6 {
        assert!(m.get(i, i).abs() < 1e-5 * scale);
    }
    for i in 1..=6 {
        for j in 1..=6 {
            if i != j {
                let sc = if i > 3 || j > 3 { exact * a } else { exact };
                assert!(m.get(i, j).abs() < 1e-4 * sc, "({i},{j}) {}", m.get(i, j));
            }
        }
    }
    assert!(m.check().relative_asymmetry < 1e-10);
    // The potential itself: phi_1 = -(a/2) cos(theta) at the centroid directions.
    let mut worst = 0.0_f64;
    for (p, phi) in mesh.panels.iter().zip(&s.potential) {
        let cos = p.centroid.x / p.centroid.length();
        worst = worst.max((phi[0] + 0.5 * a * cos).abs());
    }
    assert!(worst < 0.01 * a, "{worst}");
}

#[test]
fn sphere_direct_converges_at_second_order_and_richardson_is_accurate() {
    let exact = 2.0 / 3.0 * PI;
    let opts = Options::default();
    let st = study(|f| icosphere(1.0, f), &[3, 6, 12], &opts, None).unwrap();
    let errs: Vec<f64> = st
        .levels
        .iter()
        .map(|l| (l.solution.added_mass.get(1, 1) - exact).abs())
        .collect();
    let hs: Vec<f64> = st.levels.iter().map(|l| l.h).collect();
    for k in 0..2 {
        let p = (errs[k] / errs[k + 1]).ln() / (hs[k] / hs[k + 1]).ln();
        assert!(
            (1.8..2.2).contains(&p),
            "order {p} between levels {k} and {}",
            k + 1
        );
    }
    let po = st.observed_order.unwrap();
    assert!((1.8..2.2).contains(&po), "observed order {po}");
    let ex = st.extrapolated.get(1, 1);
    assert!(
        (ex / exact - 1.0).abs() < 2e-4,
        "extrapolated {}",
        ex / exact - 1.0
    );
}

#[test]
fn sphere_source_formulation_converges_to_the_same_answer() {
    let exact = 2.0 / 3.0 * PI;
    let opts = Options {
        formulation: Formulation::Source,
        ..Default::default()
    };
    let e: Vec<f64> = [4, 8]
        .iter()
        .map(|&f| {
            solve_closed(&icosphere(1.0, f).unwrap(), &opts)
                .unwrap()
                .added_mass
                .get(1, 1)
                / exact
                - 1.0
        })
        .collect();
    assert!(e[1].abs() < e[0].abs() && e[1].abs() < 0.04, "{e:?}");
    // Between first order and second order (the source formulation with constant panels is
    // about first order, docs/physics.md section 3).
    let p = (e[0] / e[1]).abs().log2();
    assert!((0.4..1.5).contains(&p), "source order {p}");
}

/// Spheroids, axis x, three aspect ratios each side; Richardson from the default two-level
/// study (frequencies 5 and 10: 500 and 2000 panels) against Lamb within 0.05 % (the
/// acceptance band is 0.2 %; the single 2000-panel level alone is within 0.9 %).
#[test]
fn spheroids_match_lamb() {
    let rho = 1.0;
    for ratio in [2.0, 4.0, 0.5, 0.25, 1.5, 1.0 / 1.5] {
        let a = [ratio, 1.0, 1.0];
        let lamb = lamb_ellipsoid(a, rho);
        let opts = Options {
            rho,
            ..Default::default()
        };
        let st = study(
            |f| ellipsoid(DVec3::new(a[0], a[1], a[2]), f),
            &[5, 10],
            &opts,
            None,
        )
        .unwrap();
        let m = st.extrapolated;
        for (i, name) in [
            (1, "axial"),
            (2, "lateral"),
            (3, "lateral"),
            (5, "rotation"),
            (6, "rotation"),
        ] {
            let rel = m.get(i, i) / lamb[i - 1] - 1.0;
            let single = st.levels[1].solution.added_mass.get(i, i) / lamb[i - 1] - 1.0;
            println!("spheroid a/b = {ratio}: lambda{i}{i} ({name}) single-level {single:+.3e}, extrapolated {rel:+.3e}");
            assert!(single.abs() < 1e-2, "single level {single:.3e}");
            assert!(
                rel.abs() < 5e-4,
                "ratio {ratio} {name} lambda{i}{i}: rel err {rel:.3e}"
            );
        }
        assert!(m.get(4, 4).abs() < 1e-3 * lamb[4]);
        let fine = st.levels[1].solution.added_mass;
        assert!(fine.check().relative_asymmetry < 2e-2);
    }
}

#[test]
fn translation_invariance_and_transfer_match_resolving() {
    let mesh = ellipsoid(DVec3::new(1.5, 1.0, 0.6), 5).unwrap();
    let opts = Options::default();
    let m0 = solve_closed(&mesh, &opts).unwrap().added_mass;
    // Moved mesh about its own (moved) centre: the same matrix.
    let d = DVec3::new(3.0, -2.0, 5.0);
    let moved = mesh.translated(d);
    let m1 = solve_closed(
        &moved,
        &Options {
            reference_point: d,
            ..opts
        },
    )
    .unwrap()
    .added_mass;
    let scale = m0.m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(
        m0.max_abs_diff(&m1) < 1e-8 * scale,
        "{}",
        m0.max_abs_diff(&m1)
    );
    // Re-solving about another point equals the transfer rule.
    let p = DVec3::new(0.4, -0.7, 1.1);
    let m2 = solve_closed(
        &mesh,
        &Options {
            reference_point: p,
            ..opts
        },
    )
    .unwrap()
    .added_mass;
    let mt = m0.transfer(p);
    let sc2 = mt.m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(
        m2.max_abs_diff(&mt) < 1e-9 * sc2,
        "{}",
        m2.max_abs_diff(&mt)
    );
}

#[test]
fn lu_and_gmres_agree_on_a_bem_system() {
    let mesh = ellipsoid(DVec3::new(2.0, 1.0, 0.5), 4).unwrap();
    let lu = solve_closed(
        &mesh,
        &Options {
            solver: SolverChoice::Lu,
            ..Default::default()
        },
    )
    .unwrap();
    let gm = solve_closed(
        &mesh,
        &Options {
            solver: SolverChoice::Gmres,
            ..Default::default()
        },
    )
    .unwrap();
    let d = lu.added_mass.max_abs_diff(&gm.added_mass);
    let s = lu
        .added_mass
        .m
        .iter()
        .flatten()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(d < 1e-7 * s, "{d}");
    assert!(gm.iterations > 0);
    let _ = AddedMass::ZERO;
}

/// Gauss's identity for the double layer: a closed surface seen from a point on one of its flat
/// faces subtends half the full solid angle, `sum_{j != i} D_ij = 1/2` exactly (triangles and
/// quads with coplanar neighbours).
#[test]
fn exact_doublet_rows_sum_to_one_half_on_closed_meshes() {
    use paramass_bem::kernel::{doublet_potential_exact, KPanel};
    use paramass_bem::mesh::generate::{box_mesh, sphere_latlong};
    for mesh in [
        icosphere(1.0, 3).unwrap(),
        box_mesh(DVec3::new(1.0, 2.0, 0.5), 4).unwrap(),
        sphere_latlong(1.0, 6, 8).unwrap(),
    ] {
        let kp = KPanel::all(&mesh);
        for i in (0..mesh.len()).step_by(7) {
            let x = mesh.panels[i].centroid;
            let s: f64 = (0..mesh.len())
                .filter(|&j| j != i)
                .map(|j| doublet_potential_exact(&kp[j], x))
                .sum();
            assert!((s - 0.5).abs() < 1e-12, "panel {i}: {s}");
        }
    }
}

#[test]
fn progress_callback_reaches_the_end() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let mesh = icosphere(1.0, 3).unwrap();
    let calls = AtomicUsize::new(0);
    let last = AtomicUsize::new(0);
    let cb = |done: usize, total: usize| {
        assert_eq!(total, 180);
        calls.fetch_add(1, Ordering::Relaxed);
        last.fetch_max(done, Ordering::Relaxed);
    };
    let o = Options {
        progress: Some(&cb),
        ..Default::default()
    };
    solve_closed(&mesh, &o).unwrap();
    assert!(calls.load(Ordering::Relaxed) >= 2);
    assert_eq!(last.load(Ordering::Relaxed), 180);
    // Automatic solver choice by size.
    use paramass_bem::solve::SolverUsed;
    assert_eq!(
        paramass_bem::formulation::plan(1000, &Options::default()).0,
        SolverUsed::Lu
    );
    assert_eq!(
        paramass_bem::formulation::plan(5000, &Options::default()).0,
        SolverUsed::Gmres
    );
}

/// Triaxial ellipsoid (3, 2, 1): all six diagonal entries against Lamb (arts. 114, 373), with
/// the stretched icosahedral mesh (Richardson 500/2000) and with the latitude-longitude mesh
/// whose quads are non-planar (mean-plane panels; single level, 2400 panels).
#[test]
fn triaxial_ellipsoid_matches_lamb_including_non_planar_quads() {
    use paramass_bem::mesh::generate::{ellipsoid_latlong, Axis};
    let a = [3.0, 2.0, 1.0];
    let lamb = lamb_ellipsoid(a, 1.0);
    let st = study(
        |f| ellipsoid(DVec3::new(a[0], a[1], a[2]), f),
        &[5, 10],
        &Options::default(),
        None,
    )
    .unwrap();
    for (i, l) in lamb.iter().enumerate() {
        let rel = st.extrapolated.m[i][i] / l - 1.0;
        assert!(rel.abs() < 1e-3, "lambda{0}{0}: {rel:.3e}", i + 1);
    }
    let mesh = ellipsoid_latlong(DVec3::new(a[0], a[1], a[2]), 40, 60, Axis::X).unwrap();
    assert!(mesh.panels.iter().any(|p| p.n_nodes == 4));
    let m = solve_closed(&mesh, &Options::default()).unwrap().added_mass;
    for (i, l) in lamb.iter().enumerate() {
        let rel = m.m[i][i] / l - 1.0;
        assert!(rel.abs() < 2e-2, "lat-long lambda{0}{0}: {rel:.3e}", i + 1);
    }
    assert!(m.check().relative_asymmetry < 1e-2);
}
