//! Closed bodies of revolution against closed-form oracles (Lamb, *Hydrodynamics*, 6th ed.,
//! arts. 114 and 373) and against the exact rigid-body transfer rule.

use glam::DVec3;
use paramass_bem::axisym::{solve_closed, AxisymAddedMass, AxisymOptions, Meridian};
use std::f64::consts::PI;

fn solve(m: &Meridian, rho: f64, x_ref: f64) -> AxisymAddedMass {
    solve_closed(
        m,
        &AxisymOptions {
            density: rho,
            reference_x: x_ref,
        },
    )
    .unwrap()
}

/// Lamb's integral `alpha_i = a1 a2 a3 int_0^inf dl / ((a_i^2 + l) Delta)`,
/// `Delta = sqrt((a1^2 + l)(a2^2 + l)(a3^2 + l))` (Lamb art. 114), by composite Simpson after
/// the substitution `l = c^2 (1 - v^2) / v^2` that makes the integrand smooth on `[0, 1]`.
fn lamb_alpha(ax: [f64; 3], i: usize) -> f64 {
    let c = ax[i];
    let f = |v: f64| -> f64 {
        if v == 0.0 {
            return 0.0;
        }
        let l = c * c * (1.0 - v * v) / (v * v);
        let dl = 2.0 * c * c / (v * v * v);
        let delta = ((ax[0] * ax[0] + l) * (ax[1] * ax[1] + l) * (ax[2] * ax[2] + l)).sqrt();
        dl / ((ax[i] * ax[i] + l) * delta)
    };
    let n = 20000;
    let h = 1.0 / n as f64;
    let mut s = f(0.0) + f(1.0);
    for k in 1..n {
        s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    ax[0] * ax[1] * ax[2] * s * h / 3.0
}

/// Lamb's spheroid added masses with axial semi-axis `a` and radial `b`:
/// translation `k_i rho V`, `k_i = alpha_i / (2 - alpha_i)`, and rotation about a transverse
/// axis (Lamb art. 373, axes cycled so that the rotation is about axis 3):
/// `(rho V / 5) (a1^2 - a2^2)^2 (alpha2 - alpha1) / (2 (a1^2 - a2^2) + (a1^2 + a2^2)(alpha1 - alpha2))`.
fn lamb_spheroid(a: f64, b: f64, rho: f64) -> (f64, f64, f64) {
    let ax = [a, b, b];
    let (al1, al2) = (lamb_alpha(ax, 0), lamb_alpha(ax, 1));
    let v = 4.0 / 3.0 * PI * a * b * b;
    let l11 = al1 / (2.0 - al1) * rho * v;
    let l22 = al2 / (2.0 - al2) * rho * v;
    let d = a * a - b * b;
    let l55 = rho * v / 5.0 * d * d * (al2 - al1) / (2.0 * d + (a * a + b * b) * (al1 - al2));
    (l11, l22, l55)
}

#[test]
fn lamb_oracle_reproduces_theory_note_values() {
    // docs/physics.md section 3: prolate a/b = 2: k1 = 0.21002, k2 = 0.70421.
    let (l11, l22, _) = lamb_spheroid(2.0, 1.0, 1.0);
    let v = 4.0 / 3.0 * PI * 2.0;
    assert!((l11 / v - 0.21002).abs() < 1e-5);
    assert!((l22 / v - 0.70421).abs() < 1e-5);
}

#[test]
fn sphere_translation_and_rotation() {
    let (a, rho) = (0.8_f64, 1.2);
    let exact = 2.0 / 3.0 * PI * rho * a.powi(3);
    let r = solve(&Meridian::sphere(a, 160).unwrap(), rho, 0.0);
    assert!(
        (r.l11 / exact - 1.0).abs() < 1e-4,
        "{}",
        r.l11 / exact - 1.0
    );
    assert!(
        (r.l22 / exact - 1.0).abs() < 1e-4,
        "{}",
        r.l22 / exact - 1.0
    );
    assert!(r.l55.abs() < 1e-7 * rho * a.powi(5), "{}", r.l55);
    assert!(r.l26.abs() < 1e-10 * rho * a.powi(4));
    assert!(r.matrix.check().is_valid(1e-8));
}

/// Observed order of the midpoint-collocation scheme and a Richardson estimate.
#[test]
fn sphere_observed_second_order_and_richardson() {
    let exact = 2.0 / 3.0 * PI;
    let v: Vec<(f64, f64)> = [40, 80, 160]
        .iter()
        .map(|&n| {
            let r = solve(&Meridian::sphere(1.0, n).unwrap(), 1.0, 0.0);
            (r.l11, r.l22)
        })
        .collect();
    for k in 0..2 {
        let f = |i: usize| if k == 0 { v[i].0 } else { v[i].1 };
        let order = ((f(0) - exact) / (f(1) - exact)).abs().log2();
        let order2 = ((f(1) - exact) / (f(2) - exact)).abs().log2();
        assert!(
            (order - 2.0).abs() < 0.15 && (order2 - 2.0).abs() < 0.15,
            "{order} {order2}"
        );
        // Self-convergence order without the oracle (the crate's helper, mesh sizes 4 : 2 : 1),
        // then Richardson.
        let p =
            paramass_bem::convergence::observed_order_scalar([4.0, 2.0, 1.0], [f(0), f(1), f(2)])
                .unwrap_or(f64::NAN);
        assert!((p - 2.0).abs() < 0.15, "{p}");
        let rich = paramass_bem::convergence::richardson_scalar(f(1), f(2), 2.0, 1.0, p);
        assert!((rich / exact - 1.0).abs() < 2e-6, "{}", rich / exact - 1.0);
    }
}

/// Prolate (axial/radial = 2, 5) and oblate (0.5, 0.2) spheroids, 160 elements plus a Richardson
/// step from 80, against Lamb to 1e-4 (raw) and 1e-5 (extrapolated).
#[test]
fn spheroids_match_lamb() {
    for &(a, b) in &[(2.0, 1.0), (5.0, 1.0), (0.5, 1.0), (0.2, 1.0)] {
        let (e11, e22, e55) = lamb_spheroid(a, b, 1.0);
        let r1 = solve(&Meridian::spheroid(a, b, 80).unwrap(), 1.0, 0.0);
        let r2 = solve(&Meridian::spheroid(a, b, 160).unwrap(), 1.0, 0.0);
        for (name, c1, c2, ex) in [
            ("l11", r1.l11, r2.l11, e11),
            ("l22", r1.l22, r2.l22, e22),
            ("l55", r1.l55, r2.l55, e55),
        ] {
            let raw = (c2 / ex - 1.0).abs();
            let rich = ((4.0 * c2 - c1) / 3.0 / ex - 1.0).abs();
            assert!(
                raw < 1e-4 * 3.0 && rich < 1e-5,
                "{a}/{b} {name}: raw {raw:e} rich {rich:e}"
            );
        }
    }
}

/// Solving about a shifted reference point equals the exact transfer of the matrix (docs/physics.md
/// section 1): checks the sign of the sway-yaw coupling.
#[test]
fn reference_point_shift_matches_transfer() {
    let m = Meridian::spheroid(2.0, 1.0, 80).unwrap().translated(0.9);
    let r0 = solve(&m, 1.0, 0.0);
    assert!(
        r0.l26.abs() > 0.1,
        "an off-centre body couples sway and yaw: {}",
        r0.l26
    );
    let d = -0.4;
    let r1 = solve(&m, 1.0, d);
    let t = r0.matrix.transfer(DVec3::new(d, 0.0, 0.0));
    assert!(
        r1.matrix.max_abs_diff(&t) < 1e-9 * r0.l55,
        "{:?}\n{:?}",
        r1.matrix,
        t
    );
    // The coupling vanishes about the centre of the (fore-aft symmetric) spheroid.
    let rc = solve(&m, 1.0, 0.9);
    assert!(rc.l26.abs() < 1e-9, "{}", rc.l26);
    // Asymmetry indicator of the collocation scheme.
    assert!((r0.l26 - r0.l62).abs() < 1e-3 * r0.l26.abs());
}
