//! Mesh families of flat and curved open shells for accuracy studies (tests, examples, benches):
//! the ways users mesh a disk-like sheet, mapped onto a disk, an elliptic disk or a spherical
//! cap.
//!
//! Every family is first made on the unit disk `|p| <= 1` of the plane and then mapped:
//! - [`Sheet::Disk`] `(y, z) = a p` in the plane `x = 0`;
//! - [`Sheet::Ellipse`] `(y, z) = (a p1, b p2)`;
//! - [`Sheet::Cap`] of sphere radius `R` and half-angle `alpha`: the point at `|p| = s`, angle
//!   `theta` goes to polar angle `t = alpha s`, i.e. `(R (cos t - cos alpha), R sin t cos theta,
//!   R sin t sin theta)` (the repository's placement convention: rim in `x = 0`, bulging to
//!   `+x`; the point of [`crate::axisym::CapGeometry::point`]).
//!
//! Families ([`Family`]): structured polar quadrilaterals and triangles with uniform,
//! rim-clustered (geometric), cosine and graded (quadratic) radial spacing; unstructured
//! Delaunay triangulations (Bowyer-Watson, written here) of jittered points with uniform or
//! rim-graded spacing; layered ("frontal") points in rings parallel to the rim; a Cartesian grid
//! clipped to the disk with the rim points snapped on, which makes slivers at the rim.

use std::f64::consts::PI;

use glam::{DVec2, DVec3};

use super::{Mesh, MeshError};

/// The surface a unit-disk mesh is mapped onto.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sheet {
    /// Flat disk of radius `a`, plane `x = 0`.
    Disk { a: f64 },
    /// Flat elliptic disk, semi-axes `a` (along y) and `b` (along z), plane `x = 0`.
    Ellipse { a: f64, b: f64 },
    /// Spherical cap of sphere radius `r` and half-angle `alpha` (rad).
    Cap { r: f64, alpha: f64 },
}

/// How the unit disk is meshed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Polar quadrilaterals (triangles at the centre), uniform radial spacing.
    QuadUniform,
    /// Polar quadrilaterals, ring widths falling geometrically (ratio 0.9) towards the rim.
    QuadRim,
    /// Polar quadrilaterals, cosine spacing `r = sin(pi i / 2n)`.
    QuadCosine,
    /// Polar quadrilaterals, quadratic grading `r = 1 - (1 - i/n)^2`.
    QuadGraded,
    /// Polar quadrilaterals split into triangles (alternating diagonals), uniform.
    TriUniform,
    /// The same, geometric rim clustering.
    TriRim,
    /// The same, quadratic grading.
    TriGraded,
    /// Delaunay triangulation of jittered points, uniform spacing.
    Delaunay,
    /// Delaunay triangulation of jittered points, spacing shrinking 4:1 towards the rim.
    DelaunayGraded,
    /// Delaunay of points on rings parallel to the rim with the spacing of the rim (frontal).
    Frontal,
    /// A Cartesian grid clipped to the disk, rim points snapped on: slivers at the rim.
    CartesianSnapped,
}

impl Family {
    /// Every family.
    pub const ALL: [Family; 11] = [
        Family::QuadUniform,
        Family::QuadRim,
        Family::QuadCosine,
        Family::QuadGraded,
        Family::TriUniform,
        Family::TriRim,
        Family::TriGraded,
        Family::Delaunay,
        Family::DelaunayGraded,
        Family::Frontal,
        Family::CartesianSnapped,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Family::QuadUniform => "quad-uniform",
            Family::QuadRim => "quad-rim",
            Family::QuadCosine => "quad-cosine",
            Family::QuadGraded => "quad-graded",
            Family::TriUniform => "tri-uniform",
            Family::TriRim => "tri-rim",
            Family::TriGraded => "tri-graded",
            Family::Delaunay => "delaunay",
            Family::DelaunayGraded => "delaunay-graded",
            Family::Frontal => "frontal",
            Family::CartesianSnapped => "cartesian-snapped",
        }
    }
}

/// A small deterministic generator (SplitMix64), so the meshes are the same on every machine.
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Next value in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Radii `0 = r_0 < ... < r_n = 1` of a polar mesh.
fn radii(n: usize, family: Family) -> Vec<f64> {
    let u = |i: usize| i as f64 / n as f64;
    match family {
        Family::QuadRim | Family::TriRim => {
            let q: f64 = 0.9;
            let total: f64 = (0..n).map(|i| q.powi(i as i32)).sum();
            let mut r = vec![0.0];
            let mut acc = 0.0;
            for i in 0..n {
                acc += q.powi(i as i32) / total;
                r.push(acc);
            }
            r[n] = 1.0;
            r
        }
        Family::QuadCosine => (0..=n).map(|i| (0.5 * PI * u(i)).sin()).collect(),
        Family::QuadGraded | Family::TriGraded => {
            (0..=n).map(|i| 1.0 - (1.0 - u(i)).powi(2)).collect()
        }
        _ => (0..=n).map(u).collect(),
    }
}

/// A polar mesh of the unit disk: `n_r` rings of `n_az` panels (triangles at the centre).
fn polar(n_r: usize, n_az: usize, family: Family, split: bool) -> (Vec<DVec2>, Vec<Vec<usize>>) {
    let r = radii(n_r, family);
    let mut pts = vec![DVec2::ZERO];
    for &ri in &r[1..] {
        for j in 0..n_az {
            let t = 2.0 * PI * j as f64 / n_az as f64;
            pts.push(DVec2::new(ri * t.cos(), ri * t.sin()));
        }
    }
    let id = |ring: usize, j: usize| {
        if ring == 0 {
            0
        } else {
            1 + (ring - 1) * n_az + j % n_az
        }
    };
    let mut faces = Vec::new();
    for ring in 0..n_r {
        for j in 0..n_az {
            if ring == 0 {
                faces.push(vec![0, id(1, j), id(1, j + 1)]);
                continue;
            }
            let (a, b, c, d) = (
                id(ring, j),
                id(ring + 1, j),
                id(ring + 1, j + 1),
                id(ring, j + 1),
            );
            if split {
                if (ring + j) % 2 == 0 {
                    faces.push(vec![a, b, c]);
                    faces.push(vec![a, c, d]);
                } else {
                    faces.push(vec![a, b, d]);
                    faces.push(vec![b, c, d]);
                }
            } else {
                faces.push(vec![a, b, c, d]);
            }
        }
    }
    (pts, faces)
}

/// Delaunay triangulation of `pts` (Bowyer 1981, Watson 1981: insert points one by one, remove
/// the triangles whose circumcircle holds the point, join the cavity's boundary to it).
/// `O(n^2)`; counter-clockwise triangles; triangles of zero area are dropped.
pub fn delaunay(pts: &[DVec2]) -> Vec<[usize; 3]> {
    let n = pts.len();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in pts {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let c = 0.5 * (lo + hi);
    let s = (hi - lo).max_element().max(1e-300) * 20.0;
    let mut all = pts.to_vec();
    all.push(c + DVec2::new(-s, -s));
    all.push(c + DVec2::new(s, -s));
    all.push(c + DVec2::new(0.0, s));
    // triangle with its circumcircle (centre, radius^2)
    let circ = |t: [usize; 3], all: &[DVec2]| -> (DVec2, f64) {
        let (a, b, c) = (all[t[0]], all[t[1]], all[t[2]]);
        let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
        if d.abs() < 1e-300 {
            return (a, f64::INFINITY);
        }
        let (a2, b2, c2) = (a.length_squared(), b.length_squared(), c.length_squared());
        let ux = (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d;
        let uy = (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d;
        let o = DVec2::new(ux, uy);
        (o, (a - o).length_squared())
    };
    let mut tris: Vec<([usize; 3], DVec2, f64)> = Vec::new();
    let t0 = [n, n + 1, n + 2];
    let (o, r2) = circ(t0, &all);
    tris.push((t0, o, r2));
    for i in 0..n {
        let p = all[i];
        let mut edges: Vec<(usize, usize)> = Vec::new();
        let mut keep = Vec::with_capacity(tris.len());
        for t in tris.drain(..) {
            if (p - t.1).length_squared() < t.2 * (1.0 - 1e-12) {
                let v = t.0;
                for k in 0..3 {
                    edges.push((v[k], v[(k + 1) % 3]));
                }
            } else {
                keep.push(t);
            }
        }
        tris = keep;
        // boundary of the cavity: edges that appear once (in either direction)
        let mut boundary = Vec::new();
        for (k, &(a, b)) in edges.iter().enumerate() {
            let shared = edges
                .iter()
                .enumerate()
                .any(|(m, &(c, d))| m != k && ((c == b && d == a) || (c == a && d == b)));
            if !shared {
                boundary.push((a, b));
            }
        }
        for (a, b) in boundary {
            let t = [a, b, i];
            let (o, r2) = circ(t, &all);
            tris.push((t, o, r2));
        }
    }
    tris.into_iter()
        .filter(|(t, _, _)| t.iter().all(|&k| k < n))
        .filter_map(|(t, _, _)| {
            let (a, b, c) = (all[t[0]], all[t[1]], all[t[2]]);
            let area = (b - a).perp_dot(c - a);
            let scale = (b - a).length_squared().max((c - a).length_squared());
            if area.abs() <= 1e-12 * scale {
                None
            } else if area > 0.0 {
                Some(t)
            } else {
                Some([t[0], t[2], t[1]])
            }
        })
        .collect()
}

/// Points of the unit disk for the unstructured families, about `target` triangles.
fn scattered(family: Family, target: usize, seed: u64) -> Vec<DVec2> {
    let mut rng = SplitMix(seed);
    let mut pts = Vec::new();
    match family {
        Family::Delaunay | Family::DelaunayGraded | Family::Frontal => {
            // spacing h(s) at radius s: uniform, or falling 4:1 towards the rim
            let graded = family == Family::DelaunayGraded;
            let h_of = |s: f64, h0: f64| {
                if graded {
                    h0 * (1.0 - 0.75 * s)
                } else {
                    h0
                }
            };
            // triangles ~ 2 * points; points ~ int 2 pi s ds / (h^2 sqrt(3)/2)
            let count = |h0: f64| {
                let mut n = 0.0;
                let m = 200;
                for i in 0..m {
                    let s = (i as f64 + 0.5) / m as f64;
                    let h = h_of(s, h0);
                    n += 2.0 * PI * s / m as f64 / (h * h * 3f64.sqrt() / 2.0);
                }
                2.0 * n
            };
            let mut h0 = 0.1;
            for _ in 0..60 {
                h0 *= (count(h0) / target as f64).sqrt().clamp(0.5, 2.0);
            }
            // rings from the rim inwards, spaced by the local h
            let mut s = 1.0;
            let mut ring = 0usize;
            while s > 0.0 {
                let h = h_of(s, h0);
                let m = ((2.0 * PI * s / h).round() as usize).max(1);
                let phase = if family == Family::Frontal {
                    0.5 * (ring % 2) as f64
                } else {
                    rng.next_f64()
                };
                for j in 0..m {
                    let t = 2.0 * PI * (j as f64 + phase) / m as f64;
                    let mut p = DVec2::new(s * t.cos(), s * t.sin());
                    if ring > 0 && family != Family::Frontal {
                        // jitter interior points by up to 0.3 h
                        p += DVec2::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * (0.6 * h);
                        if p.length() > s.min(1.0 - 0.3 * h) {
                            p *= s.min(1.0 - 0.3 * h) / p.length();
                        }
                    }
                    pts.push(p);
                }
                ring += 1;
                s -= h * 3f64.sqrt() / 2.0;
                if s < 0.5 * h_of(0.0, h0) {
                    pts.push(DVec2::ZERO);
                    break;
                }
            }
        }
        _ => {
            // Cartesian grid of spacing h inside, rim points at spacing h
            let h = (PI / (target as f64 / 2.0)).sqrt();
            let m = (1.0 / h).ceil() as i64;
            for i in -m..=m {
                for j in -m..=m {
                    let p = DVec2::new(i as f64 * h, j as f64 * h);
                    if p.length() < 1.0 - 0.05 * h {
                        pts.push(p);
                    }
                }
            }
            let nb = (2.0 * PI / h).round() as usize;
            for k in 0..nb {
                let t = 2.0 * PI * k as f64 / nb as f64;
                pts.push(DVec2::new(t.cos(), t.sin()));
            }
        }
    }
    pts
}

/// The unit-disk mesh of `family` with about `target` panels (`seed` for the random
/// families).
pub fn unit_disk(family: Family, target: usize, seed: u64) -> (Vec<DVec2>, Vec<Vec<usize>>) {
    match family {
        Family::QuadUniform | Family::QuadRim | Family::QuadCosine | Family::QuadGraded => {
            let n_r = ((target as f64 / 3.0).sqrt().round() as usize).max(2);
            polar(n_r, 3 * n_r, family, false)
        }
        Family::TriUniform | Family::TriRim | Family::TriGraded => {
            let n_r = ((target as f64 / 6.0).sqrt().round() as usize).max(2);
            polar(n_r, 3 * n_r, family, true)
        }
        _ => {
            let pts = scattered(family, target, seed);
            let tris = delaunay(&pts);
            (pts, tris.into_iter().map(|t| t.to_vec()).collect())
        }
    }
}

/// Maps a unit-disk point onto `sheet`.
pub fn map(sheet: Sheet, p: DVec2) -> DVec3 {
    match sheet {
        Sheet::Disk { a } => DVec3::new(0.0, a * p.x, a * p.y),
        Sheet::Ellipse { a, b } => DVec3::new(0.0, a * p.x, b * p.y),
        Sheet::Cap { r, alpha } => {
            let s = p.length();
            let t = alpha * s;
            let (c, sn) = if s > 0.0 {
                (p.x / s, p.y / s)
            } else {
                (1.0, 0.0)
            };
            // The cap of the meridian and 3D generators (same placement).
            let (x, rad) = crate::axisym::CapGeometry {
                sphere_radius: r,
                half_angle: alpha,
                vent_radius: 0.0,
            }
            .point(t);
            DVec3::new(x, rad * c, rad * sn)
        }
    }
}

/// The mesh of `family` on `sheet` with about `target` panels.
pub fn sheet_mesh(
    sheet: Sheet,
    family: Family,
    target: usize,
    seed: u64,
) -> Result<Mesh, MeshError> {
    let (pts, faces) = unit_disk(family, target, seed);
    let v: Vec<DVec3> = pts.iter().map(|&p| map(sheet, p)).collect();
    Mesh::new(v, &faces)
}

/// Lamb's coefficients of a triaxial ellipsoid (Lamb, *Hydrodynamics*, art. 114; docs/physics.md
/// section 3): `alpha_i = a1 a2 a3 int_0^inf dl / ((a_i^2 + l) Delta)`,
/// `Delta = sqrt((a1^2 + l)(a2^2 + l)(a3^2 + l))`, by Gauss-Legendre in `s = ln l` over
/// `[ln(1e-8 min a^2), ln(1e10 max a^2)]` plus the tail `int_L^inf l^-5/2 = 2/3 L^-3/2` and the
/// head `l < l0`, where the integrand is `1 / (a_i^2 a1 a2 a3)` to first order.
pub fn ellipsoid_alphas(a: [f64; 3]) -> [f64; 3] {
    let amin = a.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    let amax = a.iter().fold(0.0f64, |m, &x| m.max(x));
    let (l0, l1) = (1e-8 * amin * amin, 1e10 * amax * amax);
    let (s0, s1) = (l0.ln(), l1.ln());
    let prod = a[0] * a[1] * a[2];
    let g = crate::axisym::numerics::gauss_legendre(16);
    let panels = 400;
    std::array::from_fn(|i| {
        let mut sum = 0.0;
        for k in 0..panels {
            let (lo, hi) = (
                s0 + (s1 - s0) * k as f64 / panels as f64,
                s0 + (s1 - s0) * (k + 1) as f64 / panels as f64,
            );
            for &(t, w) in &g {
                let s = lo + (hi - lo) * t;
                let l = s.exp();
                let delta = ((a[0] * a[0] + l) * (a[1] * a[1] + l) * (a[2] * a[2] + l)).sqrt();
                sum += w * (hi - lo) * l / ((a[i] * a[i] + l) * delta);
            }
        }
        let head = l0 / (a[i] * a[i] * prod);
        let tail = 2.0 / 3.0 * l1.powf(-1.5);
        prod * (sum + head + tail)
    })
}

/// Added mass of an ellipsoid (semi-axes `a` along x, y, z), density 1, about its centre:
/// translation `k_i V` with `k_i = alpha_i / (2 - alpha_i)`, rotation about axis 1 (Lamb art.
/// 373) `(V/5) (a2^2 - a3^2)^2 (alpha3 - alpha2) / (2 (a2^2 - a3^2) + (a2^2 + a3^2)
/// (alpha2 - alpha3))`, and cyclically. A very thin ellipsoid gives the elliptic-disk limits.
pub fn ellipsoid_diagonal(a: [f64; 3]) -> [f64; 6] {
    let al = ellipsoid_alphas(a);
    let v = 4.0 / 3.0 * PI * a[0] * a[1] * a[2];
    let mut out = [0.0; 6];
    for i in 0..3 {
        out[i] = al[i] / (2.0 - al[i]) * v;
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let (bj, bk) = (a[j] * a[j], a[k] * a[k]);
        let num = (bj - bk).powi(2) * (al[k] - al[j]);
        let den = 2.0 * (bj - bk) + (bj + bk) * (al[j] - al[k]);
        out[3 + i] = if num == 0.0 { 0.0 } else { v / 5.0 * num / den };
    }
    out
}

/// Complete elliptic integral of the second kind `E(m)`, `m = e^2`, `0 <= m <= 1`: the
/// arithmetic-geometric mean of [`crate::axisym::ring::ellip_ke`] (Abramowitz & Stegun 17.6;
/// `E` within 1e-15 relative for `m <= 0.999`) with `m1 = 1 - m`.
pub fn elliptic_e(m: f64) -> f64 {
    crate::axisym::ring::ellip_ke(m, 1.0 - m).1
}

/// The exact diagonal (density 1) of each sheet about the origin (the rim centre), in the
/// mesh axes (normal x). Disk: `8/3 a^3`, `16/45 a^5` (Lamb); elliptic disk: broadside
/// `(4/3) pi a b^2 / E(e)` (`a >= b`, `e^2 = 1 - b^2/a^2`), rotations from Lamb's ellipsoid
/// formula at thickness `1e-7 b` (the limit); cap: the axisymmetric Galerkin sheet on 64 graded
/// elements (`axisym::solve`, within a few 1e-6 of the closed forms; AXISYM.md), about the rim
/// centre.
pub fn exact_diagonal(sheet: Sheet) -> [f64; 6] {
    match sheet {
        Sheet::Disk { a } => [
            8.0 / 3.0 * a.powi(3),
            0.0,
            0.0,
            0.0,
            16.0 / 45.0 * a.powi(5),
            16.0 / 45.0 * a.powi(5),
        ],
        Sheet::Ellipse { a, b } => {
            let (big, small) = (a.max(b), a.min(b));
            let broad =
                4.0 / 3.0 * PI * big * small * small / elliptic_e(1.0 - (small / big).powi(2));
            let d = ellipsoid_diagonal([1e-7 * small, a, b]);
            [broad, 0.0, 0.0, 0.0, d[4], d[5]]
        }
        Sheet::Cap { r, alpha } => {
            let m = crate::axisym::Meridian::spherical_cap(
                r,
                alpha,
                0.0,
                64,
                crate::axisym::Spacing::EDGE,
            )
            .expect("valid cap");
            // The generated cap's rim centre is the origin.
            let s = crate::axisym::solve(
                &m,
                &crate::axisym::AxisymOptions {
                    density: 1.0,
                    reference_x: 0.0,
                },
            )
            .expect("axisymmetric cap");
            [s.l11, s.l22, s.l22, 0.0, s.l55, s.l55]
        }
    }
}

/// The sheets of the accuracy study: unit disk, elliptic disks 2:1 and 4:1 (semi-axes 1 and
/// 1/2, 1/4), spherical caps of unit sphere radius with half-angles 30, 45 and 60 degrees
/// (opening angles 60, 90, 120 degrees).
pub fn sheets() -> Vec<(&'static str, Sheet)> {
    vec![
        ("disk", Sheet::Disk { a: 1.0 }),
        ("ellipse-2", Sheet::Ellipse { a: 1.0, b: 0.5 }),
        ("ellipse-4", Sheet::Ellipse { a: 1.0, b: 0.25 }),
        (
            "cap-60",
            Sheet::Cap {
                r: 1.0,
                alpha: PI / 6.0,
            },
        ),
        (
            "cap-90",
            Sheet::Cap {
                r: 1.0,
                alpha: PI / 4.0,
            },
        ),
        (
            "cap-120",
            Sheet::Cap {
                r: 1.0,
                alpha: PI / 3.0,
            },
        ),
    ]
}

/// Smallest interior angle (degrees) of the triangles and quadrilaterals of a mesh.
pub fn min_angle_deg(mesh: &Mesh) -> f64 {
    let mut best = 180.0f64;
    for p in &mesh.panels {
        let v = p.node_slice();
        let k = v.len();
        for i in 0..k {
            let a = mesh.vertices[v[(i + k - 1) % k]] - mesh.vertices[v[i]];
            let b = mesh.vertices[v[(i + 1) % k]] - mesh.vertices[v[i]];
            let ang = a.angle_between(b).to_degrees();
            best = best.min(ang);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lamb's formulas reproduce the disk's closed forms in the thin limit, and the sphere's.
    #[test]
    fn ellipsoid_oracles_reproduce_known_limits() {
        let d = ellipsoid_diagonal([1e-7, 1.0, 1.0]);
        assert!((d[0] / (8.0 / 3.0) - 1.0).abs() < 1e-5, "{}", d[0]);
        assert!((d[4] / (16.0 / 45.0) - 1.0).abs() < 1e-5, "{}", d[4]);
        let s = ellipsoid_diagonal([1.0, 1.0, 1.0]);
        assert!((s[0] / (2.0 / 3.0 * PI) - 1.0).abs() < 1e-9, "{}", s[0]);
        // E(0) = pi/2, E(0.5) = 1.3506438810476755 (A&S table 17.1)
        assert!((elliptic_e(0.0) - PI / 2.0).abs() < 1e-14);
        assert!((elliptic_e(0.5) - 1.350_643_881_047_675_5).abs() < 1e-12);
        assert!((elliptic_e(1.0) - 1.0).abs() < 1e-14);
        // thin elliptic disk broadside against (4/3) pi a b^2 / E(e)
        let e = ellipsoid_diagonal([1e-7, 1.0, 0.5]);
        let broad = 4.0 / 3.0 * PI * 0.25 / elliptic_e(0.75);
        assert!((e[0] / broad - 1.0).abs() < 1e-5, "{} {broad}", e[0]);
    }

    #[test]
    fn delaunay_of_a_square_grid_covers_it() {
        let mut pts = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                pts.push(DVec2::new(i as f64, j as f64 * 1.01 + 0.001 * i as f64));
            }
        }
        let t = delaunay(&pts);
        let area: f64 = t
            .iter()
            .map(|t| 0.5 * (pts[t[1]] - pts[t[0]]).perp_dot(pts[t[2]] - pts[t[0]]))
            .sum();
        assert!((area - 4.0 * 4.04 - 0.016).abs() < 0.05, "{area}");
        assert!(t.len() == 32, "{}", t.len());
    }

    #[test]
    fn every_family_meshes_the_disk_with_about_the_target_count() {
        for f in Family::ALL {
            let m = sheet_mesh(Sheet::Disk { a: 1.0 }, f, 600, 7).unwrap();
            let r = m.check();
            assert_eq!(r.inconsistent_edges, 0, "{}", f.name());
            assert_eq!(r.nonmanifold_edges, 0, "{}", f.name());
            assert!(r.degenerate_panels.is_empty(), "{}", f.name());
            assert!(
                (m.area() - PI).abs() < 0.02 * PI,
                "{} area {}",
                f.name(),
                m.area()
            );
            assert!(
                (300..1200).contains(&m.len()),
                "{}: {} panels",
                f.name(),
                m.len()
            );
        }
    }
}
