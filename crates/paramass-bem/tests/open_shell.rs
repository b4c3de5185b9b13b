//! Open-shell (doublet-sheet) solver against closed forms (Lamb, *Hydrodynamics*, 6th ed.):
//! the thin circular disk, broadside `(8/3) rho a^3` and rotation about a diameter
//! `(16/45) rho a^5`; a closed sphere as a sheet (exterior plus interior fluid, `2 pi rho a^3`).

use std::f64::consts::PI;

use glam::DVec3;
use paramass_bem::mesh::generate::icosphere;
use paramass_bem::open_shell::{free_edges, generate, solve_open, EdgeTreatment};
use paramass_bem::AddedMass;

const L11: f64 = 8.0 / 3.0;
const L55: f64 = 16.0 / 45.0;

fn disk(nr: usize, edge: EdgeTreatment) -> AddedMass {
    let m = generate::disk(1.0, nr, 3 * nr, false).unwrap();
    solve_open(&m, 1.0, DVec3::ZERO, edge, None)
        .unwrap()
        .added_mass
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

#[test]
fn disk_converges_to_lamb_with_observed_order_and_richardson() {
    let levels = [12usize, 16, 24];
    let h = levels.map(|n| 1.0 / n as f64);
    let r = levels.map(|n| disk(n, EdgeTreatment::default()));
    for (idx, exact, name) in [((1, 1), L11, "broadside"), ((5, 5), L55, "rotation")] {
        let f = r.map(|m| m.get(idx.0, idx.1));
        let e = f.map(|v| (v / exact - 1.0).abs());
        assert!(
            e[0] > e[1] && e[1] > e[2],
            "{name}: errors do not fall: {e:?}"
        );
        let p = observed_order(h, f);
        assert!((1.5..4.0).contains(&p), "{name}: observed order {p}");
        let rich = richardson(h, f, p);
        let err = (rich / exact - 1.0).abs();
        assert!(
            err < 2e-3,
            "{name}: Richardson {rich} vs {exact} ({:.3} %)",
            100.0 * err
        );
    }
    // Edgewise translation and roll move no fluid.
    for m in &r {
        for (i, j) in [(2, 2), (3, 3), (4, 4), (1, 5), (2, 6)] {
            assert!(
                m.get(i, j).abs() < 1e-9 * L11,
                "lambda{i}{j} = {}",
                m.get(i, j)
            );
        }
        assert!((m.get(5, 5) - m.get(6, 6)).abs() < 1e-9);
    }
}

/// Issue 5: on a single mesh of about 3 000 panels the disk is within 1 % of the exact values;
/// plain constant doublets are more than 2 % off there.
#[test]
fn disk_on_one_3000_panel_mesh_is_within_one_percent() {
    let m = disk(32, EdgeTreatment::default());
    assert!((m.get(1, 1) / L11 - 1.0).abs() < 0.01, "{}", m.get(1, 1));
    assert!((m.get(5, 5) / L55 - 1.0).abs() < 0.01, "{}", m.get(5, 5));
    let plain = disk(32, EdgeTreatment::None);
    assert!(
        plain.get(1, 1) / L11 - 1.0 > 0.02,
        "plain: {}",
        plain.get(1, 1)
    );
}

/// A closed surface solved as a doublet sheet carries its interior fluid along:
/// `(2/3) pi rho a^3 + (4/3) pi rho a^3 = 2 pi rho a^3` in translation, and no free edges.
#[test]
fn closed_sphere_as_a_sheet_includes_the_interior_fluid() {
    let mesh = icosphere(1.0, 8).unwrap();
    assert!(free_edges(&mesh).is_empty());
    let s = solve_open(&mesh, 1.0, DVec3::ZERO, EdgeTreatment::default(), None).unwrap();
    let exact = 2.0 * PI;
    for i in 1..=3 {
        let e = (s.added_mass.get(i, i) / exact - 1.0).abs();
        assert!(
            e < 0.02,
            "lambda{i}{i} = {} ({:.2} %)",
            s.added_mass.get(i, i),
            100.0 * e
        );
    }
}

/// A shallow spherical cap approaches the flat disk of the same rim radius.
#[test]
fn shallow_cap_tends_to_the_disk() {
    let nr = 12;
    let flat = disk(nr, EdgeTreatment::default()).get(1, 1);
    let mut prev = f64::INFINITY;
    for half_angle_deg in [30.0f64, 15.0, 5.0] {
        let t = half_angle_deg.to_radians();
        let radius = 1.0 / t.sin(); // rim radius 1
        let m = generate::spherical_cap(radius, t, 0.0, nr, 3 * nr, false).unwrap();
        let l = solve_open(&m, 1.0, DVec3::ZERO, EdgeTreatment::default(), None)
            .unwrap()
            .added_mass
            .get(1, 1);
        let d = (l / flat - 1.0).abs();
        assert!(d < prev, "cap {half_angle_deg} deg: {d}");
        prev = d;
    }
    assert!(prev < 5e-3, "5 deg cap differs from the disk by {prev}");
}

/// Solving about another point equals transferring the matrix (same mesh, exact algebra).
#[test]
fn reference_point_transfer_equals_resolving() {
    // Vent at polar angle 0.2; sphere's centre at the origin.
    let m = generate::spherical_cap(1.0, 1.2, 0.2f64.sin(), 8, 24, false)
        .unwrap()
        .translated(DVec3::new(1.2f64.cos(), 0.0, 0.0));
    let o = solve_open(&m, 1.0, DVec3::ZERO, EdgeTreatment::default(), None)
        .unwrap()
        .added_mass;
    let p = DVec3::new(0.4, -0.1, 0.3);
    let at_p = solve_open(&m, 1.0, p, EdgeTreatment::default(), None)
        .unwrap()
        .added_mass;
    let moved = o.transfer(p);
    let scale = o.get(1, 1);
    assert!(
        at_p.max_abs_diff(&moved) < 1e-9 * scale,
        "{}",
        at_p.max_abs_diff(&moved)
    );
}

#[test]
fn refuses_when_memory_will_not_fit() {
    let m = generate::disk(1.0, 4, 8, false).unwrap();
    let e = solve_open(&m, 1.0, DVec3::ZERO, EdgeTreatment::default(), Some(1000)).unwrap_err();
    assert!(e.to_string().contains("available"), "{e}");
}
