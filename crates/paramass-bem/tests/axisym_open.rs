//! Open shells (doublet sheet) against closed forms, limits and self-convergence.
//!
//! Oracles: thin disk broadside `(8/3) rho a^3`, rotation about a diameter `(16/45) rho a^5`,
//! edgewise and roll 0 (Lamb, *Hydrodynamics*, art. 108/373 limit; docs/physics.md section 3); a closed
//! sheet carries interior fluid too, so a sphere gives `(2/3 + 4/3) pi rho a^3 = 2 pi rho a^3`
//! in translation and 0 in rotation (the interior fluid of a rotating sphere stays at rest).

use glam::DVec3;
use paramass_bem::axisym::{
    solve_closed, solve_sheet, AxisymAddedMass, AxisymOptions, CapGeometry, Meridian, Spacing,
};
use std::f64::consts::PI;

fn sheet(m: &Meridian, x_ref: f64) -> AxisymAddedMass {
    solve_sheet(
        m,
        &AxisymOptions {
            density: 1.0,
            reference_x: x_ref,
        },
    )
    .unwrap()
}

/// Observed order from three solutions on meshes refined by 2, and the Richardson estimate:
/// the crate's [`paramass_bem::convergence`] helpers (mesh sizes 4 : 2 : 1). Non-monotone levels
/// give no order, here NaN, which fails the callers' range checks.
fn order_and_richardson(f: [f64; 3]) -> (f64, f64) {
    let p =
        paramass_bem::convergence::observed_order_scalar([4.0, 2.0, 1.0], f).unwrap_or(f64::NAN);
    (
        p,
        paramass_bem::convergence::richardson_scalar(f[1], f[2], 2.0, 1.0, p),
    )
}

const DISK_L11: f64 = 8.0 / 3.0;
const DISK_L55: f64 = 16.0 / 45.0;

#[test]
fn disk_broadside_and_rotation_with_edge_grading() {
    let a = 0.7_f64;
    let rho = 1.3;
    let o = AxisymOptions {
        density: rho,
        reference_x: 0.0,
    };
    let mut l11 = [0.0; 3];
    let mut l55 = [0.0; 3];
    for (k, n) in [16, 32, 64].into_iter().enumerate() {
        let r = solve_sheet(&Meridian::disk(a, n, Spacing::EDGE).unwrap(), &o).unwrap();
        l11[k] = r.l11 / (rho * a.powi(3));
        l55[k] = r.l55 / (rho * a.powi(5));
        // Edgewise translation and the coupling vanish exactly for a flat disk (n_r = 0).
        assert!(r.l22.abs() < 1e-14 && r.l26.abs() < 1e-14);
        assert_eq!(r.matrix.get(4, 4), 0.0);
    }
    assert!((l11[2] / DISK_L11 - 1.0).abs() < 2e-5, "{l11:?}");
    assert!((l55[2] / DISK_L55 - 1.0).abs() < 5e-5, "{l55:?}");
    for (f, exact) in [(l11, DISK_L11), (l55, DISK_L55)] {
        let (p, rich) = order_and_richardson(f);
        assert!(p > 2.7 && p < 3.3, "observed order {p}");
        assert!(
            (rich / exact - 1.0).abs() < 2e-6,
            "Richardson {}",
            rich / exact - 1.0
        );
        // The solution converges from below (Galerkin: the discrete energy is a lower bound).
        assert!(f.iter().all(|&v| v < exact));
    }
}

/// Cosine clustering gives second order; uniform spacing only first order (edge singularity).
#[test]
fn disk_spacing_orders() {
    let f = |n: usize, s: Spacing| sheet(&Meridian::disk(1.0, n, s).unwrap(), 0.0).l11;
    let c = [
        f(16, Spacing::Cosine),
        f(32, Spacing::Cosine),
        f(64, Spacing::Cosine),
    ];
    let (p, rich) = order_and_richardson(c);
    assert!((p - 2.0).abs() < 0.15, "{p}");
    assert!((rich / DISK_L11 - 1.0).abs() < 1e-5);
    let u = [
        f(16, Spacing::Uniform),
        f(32, Spacing::Uniform),
        f(64, Spacing::Uniform),
    ];
    let (p, _) = order_and_richardson(u);
    assert!(p > 0.8 && p < 1.7, "{p}");
}

/// Hemispherical shell (sphere radius 1): self-convergence with an observed order and a
/// Richardson estimate; 32 elements are within 1e-4 of the extrapolated value, 128 within 1e-5,
/// and two successive Richardson estimates agree to 2e-6.
/// About the sphere's centre a rotation has no normal velocity on the shell (`(p - c) x n = 0`),
/// so `lambda55` and `lambda26` vanish there exactly: an oracle for the m = 1 rotation data.
#[test]
fn hemisphere_self_convergence() {
    let ns = [16, 32, 64, 128];
    let mut v = [[0.0; 4]; 3];
    for (k, n) in ns.into_iter().enumerate() {
        let m = Meridian::spherical_cap(1.0, PI / 2.0, 0.0, n, Spacing::EDGE).unwrap();
        // About the sphere's centre (the origin: the rim lies in x = 0).
        let c = sheet(&m, 0.0);
        assert!(
            c.l55.abs() < 2e-4 * c.l22 && c.l26.abs() < 2e-2 * c.l22,
            "{c:?}"
        );
        // About the apex (x = 1).
        let r = sheet(&m, 1.0);
        v[0][k] = r.l11;
        v[1][k] = r.l22;
        v[2][k] = r.l55;
        assert!((r.l26 - r.l62).abs() < 1e-10 * r.l22, "Galerkin symmetry");
        assert!(r.matrix.check().is_valid(1e-9));
    }
    for f in v {
        let (p1, r1) = order_and_richardson([f[0], f[1], f[2]]);
        let (p2, r2) = order_and_richardson([f[1], f[2], f[3]]);
        // Third order: curved (parabolic) elements and Graded(4) edge clustering.
        assert!(
            p1 > 2.7 && p1 < 3.3 && p2 > 2.7 && p2 < 3.3,
            "order {p1} {p2} {f:?}"
        );
        assert!((f[1] / r2 - 1.0).abs() < 1e-4, "{f:?} {r2}");
        assert!((f[3] / r2 - 1.0).abs() < 1e-5, "{f:?} {r2}");
        assert!((r1 / r2 - 1.0).abs() < 2e-6, "{f:?} {r1} {r2}");
    }
    // Bounds: the shell lies between the disk of its rim (l11 = 8/3) and the closed sphere's
    // sheet value (2 pi) in axial translation.
    assert!(v[0][3] > DISK_L11 && v[0][3] < 2.0 * PI);
}

/// A shallow cap tends to the disk of the same rim radius as its depth goes to zero; the
/// differences (axial, rotation, edgewise) shrink like depth^2.
#[test]
fn cap_tends_to_disk() {
    let mut prev = f64::INFINITY;
    for depth in [0.1, 0.03, 0.01] {
        let m = Meridian::spherical_cap_from_depth(1.0, depth, 48, Spacing::EDGE).unwrap();
        // About the apex (x = depth).
        let r = sheet(&m, depth);
        let e = (r.l11 / DISK_L11 - 1.0).abs();
        let e55 = (r.l55 / DISK_L55 - 1.0).abs();
        assert!(e < prev, "{depth}: {e}");
        assert!(e < 0.7 * depth * depth, "{depth}: {e}");
        assert!(e55 < 2.5 * depth * depth, "{depth}: {e55}");
        assert!(
            r.l22 > 0.0 && r.l22 < 1.6 * depth * depth,
            "edgewise: {}",
            r.l22
        );
        prev = e;
    }
}

/// A closed sheet sphere: exterior plus interior fluid, `2 pi rho a^3`.
#[test]
fn closed_sheet_sphere_includes_interior_fluid() {
    let mut f = [[0.0; 3]; 2];
    for (k, n) in [20, 40, 80].into_iter().enumerate() {
        let r = sheet(&Meridian::sphere(1.0, n).unwrap(), 0.0);
        f[0][k] = r.l11;
        f[1][k] = r.l22;
        assert!(r.l55.abs() < 1e-12);
    }
    for g in f {
        // Third order with curved elements (the generator supplies exact midpoints).
        let (p, rich) = order_and_richardson(g);
        assert!((p - 3.0).abs() < 0.2, "{p}");
        assert!(
            (rich / (2.0 * PI) - 1.0).abs() < 1e-6,
            "{}",
            rich / (2.0 * PI) - 1.0
        );
    }
    // The same sphere with straight elements: second order (polygonal geometry).
    let g: Vec<f64> = [20, 40, 80]
        .iter()
        .map(|&n| sheet(&Meridian::sphere(1.0, n).unwrap().polygonal(), 0.0).l11)
        .collect();
    let (p, rich) = order_and_richardson([g[0], g[1], g[2]]);
    assert!((p - 2.0).abs() < 0.15, "{p}");
    assert!((rich / (2.0 * PI) - 1.0).abs() < 1e-5);
}

/// A spherical shell closing up toward a full sphere (aperture half-angle `gap` at the skirt)
/// tends to `2 pi rho a^3` in translation and to 0 in rotation about the centre. With a
/// Richardson step (64 -> 128 elements) the lateral deficit shrinks like `gap^3` (a small
/// aperture's dipole leak), and the axial one faster.
#[test]
fn cap_closes_up_to_sphere() {
    let mut e22 = Vec::new();
    for gap in [0.2, 0.1, 0.05] {
        let r = |n| {
            let m = Meridian::spherical_cap(1.0, PI - gap, 0.0, n, Spacing::EDGE).unwrap();
            // About the sphere's centre.
            sheet(&m, CapGeometry::new(1.0, PI - gap, 0.0).unwrap().centre_x())
        };
        let (c, f) = (r(64), r(128));
        let l11 = (4.0 * f.l11 - c.l11) / 3.0;
        let l22 = (4.0 * f.l22 - c.l22) / 3.0;
        assert!(
            (l11 / (2.0 * PI) - 1.0).abs() < 1e-4 * (gap / 0.05_f64).powi(3),
            "{gap}"
        );
        assert!(l22 < 2.0 * PI);
        assert!(f.l55.abs() < 1e-6, "{gap}: {}", f.l55);
        e22.push(1.0 - l22 / (2.0 * PI));
    }
    for k in 0..2 {
        let ratio = e22[k] / e22[k + 1];
        assert!(ratio > 7.0 && ratio < 9.0, "{e22:?}");
    }
    assert!(e22[2] < 1e-4, "{e22:?}");
}

/// A small vent of radius c lowers the axial added mass in proportion to c (Rayleigh's aperture
/// conductance 2c), the lateral one much less.
#[test]
fn vented_cap_tends_to_unvented() {
    let solve = |vent: f64| {
        let m = Meridian::spherical_cap(1.0, PI / 2.0, vent, 64, Spacing::EDGE).unwrap();
        // About the sphere's centre (the origin).
        sheet(&m, 0.0)
    };
    let full = solve(0.0);
    let d: Vec<(f64, f64)> = [0.01, 0.02, 0.04]
        .iter()
        .map(|&c| {
            let r = solve(c);
            (full.l11 - r.l11, (full.l22 - r.l22).abs())
        })
        .collect();
    for k in 0..2 {
        assert!(d[k].0 > 0.0, "a vent removes added mass");
        let ratio = d[k + 1].0 / d[k].0;
        assert!((ratio - 2.0).abs() < 0.1, "{d:?}");
    }
    for &(a, l) in &d {
        assert!(l < 0.05 * a, "{d:?}");
    }
}

/// A closed thin oblate spheroid (closed-body solver) against Lamb's formula, and Lamb's formula
/// tending to the disk linearly in the thickness ratio.
#[test]
fn thin_oblate_spheroid_tends_to_disk() {
    for (eps, lamb11, lamb55) in [
        // Lamb art. 114/373 for semi-axes (eps, 1, 1), evaluated as in tests/axisym_closed.rs
        // (relative differences from the disk values 8/3 and 16/45).
        (0.04, -0.011_712_081, -0.012_525_811),
        (0.02, -0.005_903_139, -0.005_477_176),
    ] {
        let r = solve_closed(
            &Meridian::spheroid(eps, 1.0, 400).unwrap(),
            &AxisymOptions::default(),
        )
        .unwrap();
        let e11 = r.l11 / DISK_L11 - 1.0;
        let e55 = r.l55 / DISK_L55 - 1.0;
        assert!((e11 - lamb11).abs() < 3e-4, "{eps}: {e11} vs {lamb11}");
        assert!((e55 - lamb55).abs() < 3e-4, "{eps}: {e55} vs {lamb55}");
        assert!(e11.abs() < 0.3 * eps && e55.abs() < 0.35 * eps);
    }
}

/// Moving the reference point agrees with the exact transfer of the matrix (sign of lambda26).
#[test]
fn sheet_reference_shift_matches_transfer() {
    let m = Meridian::spherical_cap(1.0, 1.2, 0.1, 40, Spacing::EDGE).unwrap();
    // From the apex to 0.8 below it.
    let apex = CapGeometry::new(1.0, 1.2, 0.1).unwrap().depth();
    let r0 = sheet(&m, apex);
    assert!(r0.l26.abs() > 1e-2);
    let d = -0.8;
    let r1 = sheet(&m, apex + d);
    let t = r0.matrix.transfer(DVec3::new(d, 0.0, 0.0));
    assert!(
        r1.matrix.max_abs_diff(&t) < 1e-10,
        "{:?}\n{:?}",
        r1.matrix,
        t
    );
}

/// `solve_extrapolated` on the hemisphere (order 3): two independent extrapolations (32/64 and
/// 64/128) agree to 2e-6, and on the disk (Cosine spacing, order 2) the extrapolation hits the
/// closed form.
#[test]
fn extrapolated_solves() {
    use paramass_bem::axisym::solve_extrapolated;
    let o = AxisymOptions::default();
    let hemi = |n| Meridian::spherical_cap(1.0, PI / 2.0, 0.0, n, Spacing::EDGE);
    // The hemisphere about its apex (x = 1; about the centre lambda55 vanishes).
    let apex = AxisymOptions {
        reference_x: 1.0,
        ..o
    };
    let a = solve_extrapolated(hemi, 32, 3.0, &apex).unwrap();
    let b = solve_extrapolated(hemi, 64, 3.0, &apex).unwrap();
    for (x, y) in [
        (a.estimate.l11, b.estimate.l11),
        (a.estimate.l22, b.estimate.l22),
        (a.estimate.l55, b.estimate.l55),
    ] {
        assert!((x / y - 1.0).abs() < 2e-6, "{x} {y}");
    }
    assert!(a.fine_error_estimate < 1e-4 && b.fine_error_estimate < 0.2 * a.fine_error_estimate);
    let disk =
        solve_extrapolated(|n| Meridian::disk(1.0, n, Spacing::Cosine), 32, 2.0, &o).unwrap();
    assert!((disk.estimate.l11 / DISK_L11 - 1.0).abs() < 1e-5);
    assert!((disk.estimate.l55 / DISK_L55 - 1.0).abs() < 1e-5);
}

/// Cross-check of the two solvers on closed spheroids: the doublet sheet sees exterior plus
/// interior fluid. Inside, translation moves the fluid rigidly (`phi = U . x`), adding `rho V`;
/// rotation about z of an ellipsoidal cavity with semi-axes `a` (x) and `b` (y) has the interior
/// potential `phi = Omega (b^2 - a^2)/(a^2 + b^2) x y`, adding `(rho V / 5) (a^2 - b^2)^2 / (a^2 + b^2)`
/// (Lamb, *Hydrodynamics*, art. 110).
#[test]
fn sheet_minus_closed_is_interior_fluid() {
    let o = AxisymOptions::default();
    for &(a, b) in &[(2.0_f64, 1.0_f64), (0.5, 1.0)] {
        let v = 4.0 / 3.0 * PI * a * b * b;
        let rot = v / 5.0 * (a * a - b * b).powi(2) / (a * a + b * b);
        let mk = |n| Meridian::spheroid(a, b, n);
        let s = solve_extrapolated_pair(mk, &o, true);
        let c = solve_extrapolated_pair(mk, &o, false);
        assert!(
            ((s.0 - c.0) / v - 1.0).abs() < 2e-5,
            "{a}/{b}: {}",
            (s.0 - c.0) / v
        );
        assert!(
            ((s.1 - c.1) / v - 1.0).abs() < 2e-5,
            "{a}/{b}: {}",
            (s.1 - c.1) / v
        );
        assert!(
            ((s.2 - c.2) / rot - 1.0).abs() < 2e-4,
            "{a}/{b}: {}",
            (s.2 - c.2) / rot
        );
    }
}

/// Richardson (80 -> 160) of (l11, l22, l55) with the sheet or the closed solver.
fn solve_extrapolated_pair(
    mk: impl Fn(usize) -> Result<Meridian, paramass_bem::axisym::AxisymError>,
    o: &AxisymOptions,
    sheet_solver: bool,
) -> (f64, f64, f64) {
    let run = |n| {
        let m = mk(n).unwrap();
        if sheet_solver {
            solve_sheet(&m, o).unwrap()
        } else {
            solve_closed(&m, o).unwrap()
        }
    };
    let (c, f) = (run(80), run(160));
    let ex = |x: f64, y: f64| (4.0 * y - x) / 3.0;
    (ex(c.l11, f.l11), ex(c.l22, f.l22), ex(c.l55, f.l55))
}

/// Midpoints interpolated from the nodes alone (as for a profile read from CSV) restore third
/// order on curved shells: a hemisphere given only by its nodes.
#[test]
fn interpolated_midpoints_give_third_order() {
    let run = |n: usize| {
        let exact = Meridian::spherical_cap(1.0, PI / 2.0, 0.0, n, Spacing::EDGE).unwrap();
        let nodes_only = Meridian::new(&exact.points()).unwrap();
        assert!(nodes_only.midpoints().is_none());
        let m = nodes_only.with_interpolated_midpoints().unwrap();
        sheet(&m, 0.0)
    };
    let v: Vec<_> = [16, 32, 64].iter().map(|&n| run(n)).collect();
    let (p, rich) = order_and_richardson([v[0].l11, v[1].l11, v[2].l11]);
    assert!(p > 2.6 && p < 3.4, "{p}");
    let (p22, rich22) = order_and_richardson([v[0].l22, v[1].l22, v[2].l22]);
    assert!(p22 > 2.6 && p22 < 3.4, "{p22}");
    // Agrees with the solution on exact midpoints (the Richardson limits coincide).
    let e = |n| {
        sheet(
            &Meridian::spherical_cap(1.0, PI / 2.0, 0.0, n, Spacing::EDGE).unwrap(),
            0.0,
        )
    };
    let (e1, e2) = (e(64), e(128));
    let ex11 = e2.l11 + (e2.l11 - e1.l11) / 7.0;
    let ex22 = e2.l22 + (e2.l22 - e1.l22) / 7.0;
    assert!((rich / ex11 - 1.0).abs() < 5e-6 && (rich22 / ex22 - 1.0).abs() < 5e-6);
    // A two-element closed meridian cannot be interpolated but is still valid.
    let tiny = Meridian::new(&[(-1.0, 0.0), (0.0, 1.0), (1.0, 0.0)]).unwrap();
    assert!(tiny.with_interpolated_midpoints().is_ok());
}

/// Very shallow caps (sphere radius up to 1e6 rim radii) are generated without cancellation and
/// solve to the disk value.
#[test]
fn very_shallow_cap_is_a_disk() {
    for depth in [1e-4, 1e-6] {
        let m = Meridian::spherical_cap_from_depth(1.0, depth, 32, Spacing::EDGE).unwrap();
        let (apex, rim) = (m.points()[0], m.points()[32]);
        assert!((apex.0 - depth).abs() < 1e-12 * depth.max(1e-3) && apex.1 == 0.0);
        assert!(rim.0 == 0.0 && (rim.1 - 1.0).abs() < 1e-12);
        // About the apex.
        let r = sheet(&m, depth);
        assert!(
            (r.l11 / DISK_L11 - 1.0).abs() < 5e-5,
            "{}",
            r.l11 / DISK_L11 - 1.0
        );
        assert!(
            (r.l55 / DISK_L55 - 1.0).abs() < 1e-4,
            "{}",
            r.l55 / DISK_L55 - 1.0
        );
    }
}
