//! The per-mode error estimate of the axisymmetric path (`paramass_bem::solve` on a profile:
//! the solution against the same profile with every element split in two) against the true
//! error from closed forms: the thin disk (Lamb: `8/3 rho a^3` broadside, `16/45 rho a^5` about
//! a diameter), the hemispherical shell (`(pi + 4/3) rho a^3`, the spherical-bowl closed form),
//! the sphere (`2/3 pi rho a^3`) and a 2:1 prolate spheroid (Lamb, k1 = 0.21002, k2 = 0.70421).
//! Wanted (issue 8, item 2): the estimate covers the true error in at least 95 % of the cases,
//! and exceeds it by at most 5x where the true error is above 0.05 %.

use paramass_bem::axisym::{Meridian, Spacing};
use paramass_bem::{solve, Body, SolveOptions};
use std::f64::consts::PI;

struct Case {
    name: String,
    meridian: Meridian,
    /// (diagonal index 0-based, exact value)
    exact: Vec<(usize, f64)>,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for &n in &[4usize, 6, 8, 12, 16, 24, 32] {
        for (sp, label) in [
            (Spacing::EDGE, "graded"),
            (Spacing::Cosine, "cosine"),
            (Spacing::Uniform, "uniform"),
        ] {
            out.push(Case {
                name: format!("disk {label} {n}"),
                meridian: Meridian::disk(1.0, n, sp).unwrap(),
                exact: vec![(0, 8.0 / 3.0), (4, 16.0 / 45.0), (5, 16.0 / 45.0)],
            });
            out.push(Case {
                name: format!("hemisphere {label} {n}"),
                meridian: Meridian::spherical_cap(1.0, PI / 2.0, 0.0, n, sp).unwrap(),
                exact: vec![(0, PI + 4.0 / 3.0)],
            });
        }
        out.push(Case {
            name: format!("sphere {n}"),
            meridian: Meridian::sphere(1.0, 2 * n).unwrap(),
            exact: vec![
                (0, 2.0 / 3.0 * PI),
                (1, 2.0 / 3.0 * PI),
                (2, 2.0 / 3.0 * PI),
            ],
        });
        // Prolate spheroid a = 2, b = 1 (docs/physics.md section 3, Lamb art. 114):
        // e = sqrt(1 - b^2/a^2), alpha0 = 2 (1 - e^2)/e^3 (ln((1+e)/(1-e))/2 - e),
        // beta0 = 1/e^2 - (1 - e^2)/(2 e^3) ln((1+e)/(1-e)), k = alpha/(2 - alpha).
        let e = 0.75f64.sqrt();
        let l = ((1.0 + e) / (1.0 - e)).ln();
        let alpha0 = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * l - e);
        let beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e.powi(3)) * l;
        let (k1, k2) = (alpha0 / (2.0 - alpha0), beta0 / (2.0 - beta0));
        assert!((k1 - 0.21002).abs() < 1e-5 && (k2 - 0.70421).abs() < 1e-5);
        let v = 4.0 / 3.0 * PI * 2.0;
        out.push(Case {
            name: format!("spheroid 2:1 {n}"),
            meridian: Meridian::spheroid(2.0, 1.0, 2 * n).unwrap(),
            exact: vec![(0, k1 * v), (1, k2 * v)],
        });
    }
    out
}

#[test]
fn axisymmetric_error_estimate_covers_the_true_error() {
    let (mut covered, mut total, mut over5) = (0usize, 0usize, Vec::new());
    let mut worst_ratio = 0.0f64;
    for c in cases() {
        let s = solve(&Body::Revolution(c.meridian), &SolveOptions::default()).unwrap();
        let est = s.error_estimate.expect("an estimate");
        for (i, exact) in c.exact {
            let v = s.added_mass.m[i][i];
            let true_err = (v / exact - 1.0).abs();
            let floor = 1e-9;
            total += 1;
            if est[i] + floor >= true_err {
                covered += 1;
            } else {
                eprintln!(
                    "not covered: {} mode {i}: true {true_err:.2e} est {:.2e}",
                    c.name, est[i]
                );
            }
            if true_err > 5e-4 {
                let r = est[i] / true_err;
                worst_ratio = worst_ratio.max(r);
                if r > 5.0 {
                    over5.push(format!(
                        "{} mode {i}: true {true_err:.2e} est {:.2e}",
                        c.name, est[i]
                    ));
                }
            }
        }
    }
    let share = covered as f64 / total as f64;
    assert!(share >= 0.95, "covered {covered} of {total}");
    assert!(
        over5.is_empty(),
        "estimate over 5x the true error: {over5:?}"
    );
    eprintln!("axisymmetric error estimate: covers {covered}/{total}; worst over-estimate {worst_ratio:.2}x (true error > 0.05 %)");
}
