//! Closed-body accuracy of the corrected direct method (defect and faceting corrections,
//! `formulation::defect`, `formulation::facet`) and its error estimate, against exact values
//! (Lamb's ellipsoid coefficients, `mesh::families::ellipsoid_diagonal`) on meshes made in
//! several ways: latitude-longitude quads (as Capytaine's `mesh_sphere`), their split
//! triangles (an STL of them), icosahedral and jittered icosahedral triangles, cube-sphere quads.

use glam::DVec3;
use paramass_bem::convergence::observed_order_scalar;
use paramass_bem::formulation::{
    error_estimate, ESTIMATE_CREASE_SHARE, ESTIMATE_FLOOR, ESTIMATE_GAP_SHARE,
    SURVEYED_MAX_TURN_DEG,
};
use paramass_bem::mesh::families::ellipsoid_diagonal;
use paramass_bem::mesh::generate::*;
use paramass_bem::{solve_closed, Mesh, Options};

fn opts(corrections: bool) -> Options<'static> {
    Options {
        rho: 1.0,
        corrections,
        ..Default::default()
    }
}

/// Relative errors of the diagonal (translations; rotations where nonzero) against the exact
/// ellipsoid values.
fn errors(m: &[[f64; 6]; 6], axes: DVec3) -> Vec<(usize, f64)> {
    let ex = ellipsoid_diagonal(axes.to_array());
    (0..6)
        .filter(|&i| ex[i].abs() > 1e-6 * ex[0].abs())
        .map(|i| (i, m[i][i] / ex[i] - 1.0))
        .collect()
}

fn worst(m: &[[f64; 6]; 6], axes: DVec3) -> f64 {
    errors(m, axes).iter().fold(0.0f64, |a, e| a.max(e.1.abs()))
}

/// Each quad split into two triangles along alternating diagonals (an STL of the mesh).
fn split_quads(m: &Mesh) -> Mesh {
    let mut faces: Vec<Vec<usize>> = Vec::new();
    for (k, p) in m.panels.iter().enumerate() {
        let n = p.node_slice();
        if n.len() == 3 {
            faces.push(n.to_vec());
        } else if k % 2 == 0 {
            faces.extend([vec![n[0], n[1], n[2]], vec![n[0], n[2], n[3]]]);
        } else {
            faces.extend([vec![n[0], n[1], n[3]], vec![n[1], n[2], n[3]]]);
        }
    }
    Mesh::new(m.vertices.clone(), &faces).unwrap()
}

/// Vertices moved at random by up to `amp` mean panel sizes, then put back on the ellipsoid.
fn jitter(m: &Mesh, amp: f64, axes: DVec3, seed: u64) -> Mesh {
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let h = (m.area() / m.len() as f64).sqrt();
    let v: Vec<DVec3> = m
        .vertices
        .iter()
        .map(|x| {
            let u = *x / axes;
            (u + DVec3::new(rnd(), rnd(), rnd()) * (2.0 * amp * h)).normalize() * axes
        })
        .collect();
    let faces: Vec<Vec<usize>> = m.panels.iter().map(|p| p.node_slice().to_vec()).collect();
    Mesh::new(v, &faces).unwrap()
}

/// Cube-sphere: each face of a cube an `n x n` grid, projected radially onto the ellipsoid.
fn cube_sphere(n: usize, axes: DVec3) -> Mesh {
    let mut v: Vec<DVec3> = Vec::new();
    let mut faces: Vec<Vec<usize>> = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let base = v.len();
            for i in 0..=n {
                for j in 0..=n {
                    let (a, b) = (
                        -1.0 + 2.0 * i as f64 / n as f64,
                        -1.0 + 2.0 * j as f64 / n as f64,
                    );
                    let mut p = DVec3::ZERO;
                    p[axis] = sign;
                    p[(axis + 1) % 3] = a;
                    p[(axis + 2) % 3] = b;
                    v.push(p.normalize() * axes);
                }
            }
            for i in 0..n {
                for j in 0..n {
                    let q = |a: usize, b: usize| base + a * (n + 1) + b;
                    let f = vec![q(i, j), q(i + 1, j), q(i + 1, j + 1), q(i, j + 1)];
                    faces.push(if sign > 0.0 {
                        f
                    } else {
                        f.into_iter().rev().collect()
                    });
                }
            }
        }
    }
    // Merge the shared cube edges.
    let mut map = vec![0usize; v.len()];
    let mut kept: Vec<DVec3> = Vec::new();
    for (i, p) in v.iter().enumerate() {
        map[i] = match kept.iter().position(|q| q.distance(*p) < 1e-9) {
            Some(k) => k,
            None => {
                kept.push(*p);
                kept.len() - 1
            }
        };
    }
    let faces: Vec<Vec<usize>> = faces
        .iter()
        .map(|f| f.iter().map(|&i| map[i]).collect())
        .collect();
    let mut m = Mesh::new(kept, &faces).unwrap();
    if m.signed_volume() < 0.0 {
        m = Mesh::new(
            m.vertices.clone(),
            &m.panels
                .iter()
                .map(|p| p.node_slice().iter().rev().copied().collect::<Vec<_>>())
                .collect::<Vec<_>>(),
        )
        .unwrap();
    }
    m
}

#[test]
fn capytaine_spheres_every_mode() {
    // Capytaine 3.0.0 (direct method, its `mesh_sphere` with resolution (32, 64) and (44, 88),
    // identical meshes), measured on this machine 2026-12-16: surge -0.0457 % / +0.0040 %,
    // heave -0.1928 % / -0.0776 %. Ours, measured 2026-12-16: surge +3.5e-6 / +1.8e-6, heave
    // +1.7e-5 / +8.1e-6 (relative).
    let one = DVec3::ONE;
    for (nt, np, capy) in [(32, 64, [4.57e-4, 1.928e-3]), (44, 88, [4.0e-5, 7.76e-4])] {
        let m = sphere_latlong(1.0, nt, np).unwrap();
        let plain = solve_closed(&m, &opts(false)).unwrap();
        let cor = solve_closed(&m, &opts(true)).unwrap();
        let e = errors(&cor.added_mass.m, one);
        let (wp, wc) = (
            worst(&plain.added_mass.m, one),
            worst(&cor.added_mass.m, one),
        );
        println!("{nt}x{np}: plain worst {wp:.3e}, corrected {e:?}, Capytaine {capy:?}");
        // Surge and sway (the latitude-longitude axis is z), then heave.
        for (i, err) in e {
            let c = if i < 2 { capy[0] } else { capy[1] };
            assert!(
                err.abs() < c && err.abs() < 5e-5,
                "{nt}x{np} mode {i}: {err}"
            );
        }
        assert!(wp > 20.0 * wc, "{nt}x{np}: {wp} -> {wc}");
    }
}

#[test]
fn corrected_direct_method_converges_at_third_order_or_faster() {
    // A 2:1 oblate spheroid (latitude-longitude quads), h halved twice: the worst mode is the
    // roll about an equatorial axis. Measured 2026-12-16: -6.9e-2, -2.7e-3, -2.2e-4 (orders
    // 4.6 and 3.6 against the exact value; 4.7 from the three values alone).
    let obl = DVec3::new(1.0, 1.0, 0.5);
    let ex = ellipsoid_diagonal(obl.to_array());
    let v: Vec<f64> = [(12, 24), (24, 48), (48, 96)]
        .iter()
        .map(|&(a, b)| {
            let m = ellipsoid_latlong(obl, a, b, Axis::Z).unwrap();
            solve_closed(&m, &opts(true)).unwrap().added_mass.m[3][3]
        })
        .collect();
    let e: Vec<f64> = v.iter().map(|x| x / ex[3] - 1.0).collect();
    let p = observed_order_scalar([4.0, 2.0, 1.0], [v[0], v[1], v[2]]).unwrap();
    println!("errors {e:?}, self-convergence order {p}");
    for k in 0..2 {
        let q = (e[k] / e[k + 1]).abs().log2();
        assert!(q > 3.0, "order against the exact value {q} at step {k}");
    }
    assert!((3.0..5.5).contains(&p), "order {p}");
}

#[test]
fn gap_of_an_icosphere_is_its_volume_deficit() {
    // The gap volume between the flat panels and the smooth surface through the vertices is an
    // icosphere's volume deficit, known exactly from the mesh. The flux part of the correction,
    // -rho sum V g . v, is for a sphere in surge (grad_S phi = -(1/2)(e_x - n n_x)) half the
    // gap weighted by 1 - n_x^2, whose mean is 2/3: (V_gap / 3) / (V / 2) = (2/3) deficit of
    // lambda11 = rho V / 2 when the gap is nearly uniform, as on an icosphere.
    let m = icosphere(1.0, 10).unwrap();
    let s = solve_closed(&m, &opts(true)).unwrap();
    let c = s.corrections.unwrap();
    let v = 4.0 / 3.0 * std::f64::consts::PI;
    let deficit = (v - m.signed_volume()) / v;
    let f = c.faceting[0][0] / ellipsoid_diagonal([1.0; 3])[0];
    println!(
        "deficit {deficit}, gap volume {}, flux/lambda {f}",
        c.gap_volume / v
    );
    assert!((c.gap_volume / v / deficit - 1.0).abs() < 0.03);
    assert!((f / (2.0 / 3.0 * deficit) - 1.0).abs() < 0.05);
    // A box is flat between its edges: no lift, no gap.
    let b = box_mesh(DVec3::new(2.0, 1.0, 1.0), 8).unwrap();
    let cb = solve_closed(&b, &opts(true)).unwrap().corrections.unwrap();
    assert!(cb.max_turn.0 < 1e-9 && cb.gap_volume.abs() < 1e-12 && cb.gap_fraction.abs() < 1e-12);
    let big = cb.uncorrected[0][0].abs();
    assert!(cb.faceting.iter().flatten().all(|x| x.abs() < 1e-12 * big));
}

#[test]
fn unsigned_gap_of_a_torus_does_not_cancel() {
    // A torus (R = 2, r = 1): along the ring the smooth surface lies inside the panels' edges
    // on the inner half (measured 2026-12-16 at 48 x 24 quads: signed gap 0.558, unsigned 0.611,
    // 9.7 % more), so the signed gap partly cancels; the unsigned one
    // (formulation::Corrections::gap_fraction) does not. On a convex body the two are equal.
    use paramass_bem::formulation::facet::{faceting_measures, panel_sagittas};
    let (nu, nv) = (48, 24);
    let tau = std::f64::consts::TAU;
    let mut v = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let (u, w) = (tau * i as f64 / nu as f64, tau * j as f64 / nv as f64);
            let rho = 2.0 + w.cos();
            v.push(DVec3::new(rho * u.cos(), rho * u.sin(), w.sin()));
        }
    }
    let id = |i: usize, j: usize| (i % nu) * nv + j % nv;
    let mut faces: Vec<Vec<usize>> = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let mut torus = Mesh::new(v.clone(), &faces).unwrap();
    if torus.signed_volume() < 0.0 {
        for f in &mut faces {
            f.reverse();
        }
        torus = Mesh::new(v, &faces).unwrap();
    }
    let zero = |m: &Mesh| vec![[0.0; 6]; m.len()];
    let t = faceting_measures(&torus, &zero(&torus), DVec3::ZERO, &panel_sagittas(&torus));
    println!(
        "torus: gap {:.4e}, unsigned {:.4e}",
        t.gap_volume, t.unsigned_gap_volume
    );
    assert!(t.gap_volume > 0.0 && t.unsigned_gap_volume > 1.05 * t.gap_volume);
    let ico = icosphere(1.0, 8).unwrap();
    let c = faceting_measures(&ico, &zero(&ico), DVec3::ZERO, &panel_sagittas(&ico));
    assert!((c.unsigned_gap_volume / c.gap_volume - 1.0).abs() < 1e-12);
}

struct Case {
    name: String,
    mesh: Mesh,
    axes: DVec3,
}

fn case(name: String, mesh: Mesh, axes: DVec3) -> Case {
    Case { name, mesh, axes }
}

/// (covered, cases, largest ratio estimate / true where true > 5e-4, warned meshes: coarse
/// faceting or creases, left out of the counts).
fn survey(cases: &[Case]) -> (usize, usize, f64, Vec<String>) {
    let (mut covered, mut total, mut over) = (0, 0, 0.0f64);
    let mut warned = Vec::new();
    for c in cases {
        let s = solve_closed(&c.mesh, &opts(true)).unwrap();
        let k = s.corrections.unwrap();
        if k.max_turn.0.to_degrees() > SURVEYED_MAX_TURN_DEG || k.crease_edges > 0 {
            warned.push(c.name.clone());
            continue;
        }
        let size = (c.mesh.area() / (4.0 * std::f64::consts::PI)).sqrt();
        let est = error_estimate(&s.added_mass.m, k.gap_fraction, &k.crease_fraction, size);
        for (i, e) in errors(&s.added_mass.m, c.axes) {
            total += 1;
            let t = e.abs();
            // The per-case table: the estimate's terms (formulation::error_estimate).
            let terms = [
                ESTIMATE_FLOOR,
                ESTIMATE_GAP_SHARE * k.gap_fraction,
                (k.discretisation[i][i] / s.added_mass.m[i][i]).abs(),
                ESTIMATE_CREASE_SHARE * k.crease_fraction[i],
            ];
            println!(
                concat!(
                    "{:<24} mode {}: true {:.3e}, estimate {:.3e} ({:.2}x) = floor {:.1e}",
                    " + gap {:.3e} + crease {:.1e} (correction {:.3e})"
                ),
                c.name,
                i,
                t,
                est[i],
                est[i] / t,
                terms[0],
                terms[1],
                terms[3],
                terms[2]
            );
            if est[i] >= t {
                covered += 1;
            } else {
                println!(
                    "miss: {} mode {i}: true {t:.2e}, estimate {:.2e}",
                    c.name, est[i]
                );
            }
            if t > 5e-4 {
                over = over.max(est[i] / t);
                if est[i] / t > 5.0 {
                    println!(
                        "over 5x: {} mode {i}: true {t:.2e}, estimate {:.2e}",
                        c.name, est[i]
                    );
                }
            }
        }
    }
    (covered, total, over, warned)
}

#[test]
fn error_estimate_on_its_calibration_survey() {
    // CALIBRATION: the estimate's floor and shares were chosen on exactly these meshes
    // (formulation::error_estimate). This checks that they still hold here; the next test is
    // the check on meshes not used to choose them.
    let (one, e321, pro, obl) = (
        DVec3::ONE,
        DVec3::new(3.0, 2.0, 1.0),
        DVec3::new(2.0, 1.0, 1.0),
        DVec3::new(1.0, 1.0, 0.5),
    );
    let pro4 = DVec3::new(4.0, 1.0, 1.0);
    let mut cases = Vec::new();
    for (a, b) in [(16, 32), (24, 48), (32, 64), (44, 88)] {
        cases.push(case(
            format!("sphere ll {a}x{b}"),
            sphere_latlong(1.0, a, b).unwrap(),
            one,
        ));
    }
    for f in [6, 10, 14] {
        let m = icosphere(1.0, f).unwrap();
        cases.push(case(
            format!("sphere ico {f} jitter"),
            jitter(&m, 0.15, one, f as u64),
            one,
        ));
        cases.push(case(format!("sphere ico {f}"), m, one));
    }
    for (a, b) in [(16, 32), (24, 48), (32, 64)] {
        let m = split_quads(&sphere_latlong(1.0, a, b).unwrap());
        cases.push(case(format!("sphere ll {a}x{b} tri"), m, one));
    }
    for f in [8, 12] {
        cases.push(case(
            format!("ell321 ico {f}"),
            ellipsoid(e321, f).unwrap(),
            e321,
        ));
        cases.push(case(
            format!("prolate2 ico {f}"),
            ellipsoid(pro, f).unwrap(),
            pro,
        ));
        cases.push(case(
            format!("oblate2 ico {f}"),
            ellipsoid(obl, f).unwrap(),
            obl,
        ));
    }
    for (a, b) in [(24, 48), (32, 64)] {
        let ll = |ax: DVec3, polar: Axis| ellipsoid_latlong(ax, a, b, polar).unwrap();
        cases.push(case(format!("prolate2 ll {a}x{b}"), ll(pro, Axis::X), pro));
        cases.push(case(format!("oblate2 ll {a}x{b}"), ll(obl, Axis::Z), obl));
        cases.push(case(format!("ell321 ll {a}x{b}"), ll(e321, Axis::X), e321));
        cases.push(case(
            format!("prolate4 ll {a}x{b}"),
            ll(pro4, Axis::X),
            pro4,
        ));
    }
    let (covered, total, over, warned) = survey(&cases);
    println!("calibration: {covered}/{total} covered, largest over-estimate {over:.2}x, warned {warned:?}");
    assert_eq!(warned, ["prolate4 ll 24x48", "prolate4 ll 32x64"]);
    // Measured 2026-12-16: 101 of 103 covered (98.1 %; the misses lambda44 and lambda55 of the
    // 2:1 oblate latitude-longitude spheroid at 1152 panels, 0.27 % true, 0.19 % estimated);
    // largest over-estimate 3.7x (the surge of the icosahedral 2:1 prolate spheroid at 1280
    // panels, 0.05 % true). The requirement: at least 95 % covered, at most 5x over where the
    // true error is above 0.05 %.
    assert!(covered as f64 >= 0.95 * total as f64, "{covered}/{total}");
    assert!(over <= 5.0, "{over}");
}

#[test]
fn error_estimate_on_meshes_not_used_to_choose_it() {
    let (one, pro15, obl3, e321, pro) = (
        DVec3::ONE,
        DVec3::new(1.5, 1.0, 1.0),
        DVec3::new(1.0, 1.0, 1.0 / 3.0),
        DVec3::new(3.0, 2.0, 1.0),
        DVec3::new(2.0, 1.0, 1.0),
    );
    let mut cases = Vec::new();
    for n in [10, 16, 24] {
        cases.push(case(format!("sphere cube {n}"), cube_sphere(n, one), one));
        cases.push(case(format!("ell321 cube {n}"), cube_sphere(n, e321), e321));
    }
    for (a, b) in [(20, 40), (28, 56)] {
        cases.push(case(
            format!("sphere ll {a}x{b}"),
            sphere_latlong(1.0, a, b).unwrap(),
            one,
        ));
        let m = ellipsoid_latlong(pro15, a, b, Axis::X).unwrap();
        cases.push(case(format!("prolate1.5 ll {a}x{b}"), m, pro15));
        let m = split_quads(&ellipsoid_latlong(pro, a, b, Axis::X).unwrap());
        cases.push(case(format!("prolate2 ll {a}x{b} tri"), m, pro));
    }
    for f in [8, 12] {
        let m = jitter(&icosphere(1.0, f).unwrap(), 0.25, one, 100 + f as u64);
        cases.push(case(format!("sphere ico {f} jitter .25"), m, one));
        cases.push(case(
            format!("oblate3 ico {f}"),
            ellipsoid(obl3, f).unwrap(),
            obl3,
        ));
    }
    cases.push(case(
        "ell321 ico 10".into(),
        ellipsoid(e321, 10).unwrap(),
        e321,
    ));
    let (covered, total, over, warned) = survey(&cases);
    println!("validation: {covered}/{total} covered, largest over-estimate {over:.2}x, warned {warned:?}");
    // VALIDATION: meshes not used to choose the estimate's constants. Measured 2026-12-16: 69
    // of 69 covered; largest over-estimate 3.0x (lambda55 of the split-triangle 2:1 prolate
    // spheroid at 800 panels, 0.07 % true). The 3:2:1 cube-sphere at 600
    // panels, whose thin ends meet at more than 30 degrees (treated as creases), is warned and
    // left out. The requirement, as on the calibration set: at least 95 % covered, at most 5x.
    assert_eq!(warned, ["ell321 cube 10"]);
    assert!(covered as f64 >= 0.95 * total as f64, "{covered}/{total}");
    assert!(over <= 5.0, "{over}");
}

#[test]
fn error_estimate_covers_a_box() {
    // A 2:1:1 box: sharp edges, flow singular there, convergence at order about 1.25. The
    // reference is the value extrapolated from 2560, 5760 and 10 240 panels with the observed
    // order (not an exact value; its own error is below 0.1 % of lambda11).
    let size = DVec3::new(2.0, 1.0, 1.0);
    let diag = |n: usize| -> ([f64; 6], [f64; 6]) {
        let m = box_mesh(size, n).unwrap();
        let s = solve_closed(&m, &opts(true)).unwrap();
        let k = s.corrections.unwrap();
        let l = (m.area() / (4.0 * std::f64::consts::PI)).sqrt();
        let e = error_estimate(&s.added_mass.m, k.gap_fraction, &k.crease_fraction, l);
        (std::array::from_fn(|i| s.added_mass.m[i][i]), e)
    };
    let (d32, e32) = diag(32);
    let (d48, _) = diag(48);
    let (d64, _) = diag(64);
    let h = [1.0 / 32.0, 1.0 / 48.0, 1.0 / 64.0];
    for (n, (d, e)) in [(8, diag(8)), (16, diag(16)), (32, (d32, e32))] {
        for i in 0..6 {
            let f = [d32[i], d48[i], d64[i]];
            let p = observed_order_scalar(h, f).unwrap();
            assert!((1.0..1.5).contains(&p), "order {p}");
            let c = (f[2] - f[1]) / (h[2].powf(p) - h[1].powf(p));
            let limit = f[2] - c * h[2].powf(p);
            let t = (d[i] / limit - 1.0).abs();
            println!("box n={n} mode {i}: true {t:.3e}, estimate {:.3e}", e[i]);
            assert!(
                e[i] >= t,
                "n={n} mode {i}: true {t:.3e}, estimate {:.3e}",
                e[i]
            );
            assert!(
                e[i] < 8.0 * t,
                "n={n} mode {i}: true {t:.3e}, estimate {:.3e}",
                e[i]
            );
        }
    }
}

#[test]
fn the_source_method_carries_an_estimate_that_covers_it() {
    // The paper's source formulation (first order) through the single entry point: its estimate
    // is its distance to the corrected direct method plus that one's estimate.
    use paramass_bem::problem::{solve, Body, FormulationChoice, SolveOptions};
    for (nt, np) in [(16, 32), (32, 64)] {
        let s = solve(
            &Body::Mesh(sphere_latlong(1.0, nt, np).unwrap()),
            &SolveOptions {
                density: 1.0,
                formulation: FormulationChoice::ClosedSource,
                ..Default::default()
            },
        )
        .unwrap();
        let est = s.error_estimate.expect("an estimate");
        for (i, e) in errors(&s.added_mass.m, DVec3::ONE) {
            println!(
                "source {nt}x{np} mode {i}: true {:.3e}, estimate {:.3e}",
                e.abs(),
                est[i]
            );
            assert!(est[i] >= e.abs() && est[i] < 2.0 * e.abs());
        }
    }
}
