//! Defect correction of the constant-panel direct method: the discretisation error of the
//! piecewise-constant potential on the flat panels, computed and removed.
//!
//! # Why
//! The direct method with constant panels and centroid collocation
//! ([`super::Formulation::Direct`]) converges at second order on the polyhedron of its panels,
//! with an error of the opposite sign to the faceting error (the polyhedron's own added mass
//! is below the smooth body's). On a 2048-panel latitude-longitude sphere the two are about
//! +0.25 % and -0.36 % of the surge value and largely cancel; neither is small. This module
//! removes the first, [`super::facet`] the second.
//!
//! # Method (defect correction; Stetter 1978, "The defect correction principle and
//! discretization methods", *Numer. Math.* 29; Atkinson 1997, *The Numerical Solution of
//! Integral Equations of the Second Kind*, sec. 6.4)
//! The potential is reconstructed on each panel `j` as the quadratic
//! `phi_j + g_j . xi + 1/2 xi^T H_j xi` (`xi = y - c_j` in the panel's plane), fitted by least
//! squares to the centroid values of the panels sharing a vertex with `j` on the same side of
//! any crease ([`crate::mesh::normals::CREASE_DEG`]); with fewer than five it stays constant. The rotational
//! modes' normal velocity `n . (e x (y - x_ref))` is linear on a flat panel:
//! `sigma_j + a_j . xi`, `a_j = n_j x e`. The direct equation with these functions instead of
//! constants differs from the discrete one by the defect
//!
//! `r_i = sum_j integral_j q_j K(x_i, y) dS - sum_j integral_j (a_j . xi) G(x_i, y) dS`,
//!
//! `q_j` the non-constant part of the reconstruction, `K = dG/dn_y`. The corrected potential
//! is `phi + A^-1 (-r)` with the factorised matrix `A` of the discrete system (one step; a
//! second changes the matrix by `O(h^4)`). The added mass then integrates the reconstruction:
//! `lambda_ij = -rho sum_k [A_k phi_j n_i + 1/2 (H : M_k) n_i + g . (M_k a_ik)]`,
//! `M_k = integral_k xi xi^T dS` (the first moment vanishes about the area centroid).
//!
//! # Integrals
//! * Panels nearer than [`NEAR_RATIO`] diameters: each fan triangle split into `4^L` triangles
//!   ([`SUB_LEVELS`]), the exact constant-strength integral of each (solid angle, and `1/r` by
//!   [`crate::kernel`]) times the function at its centroid.
//! * Farther panels: the second-moment expansion `integral q K = 1/2 (H : M) K(c) +
//!   g . (M grad_y K(c))`, and `integral (a . xi) G = a . (M grad_y G(c))`; the next terms
//!   are `O((d/R)^2)` smaller.
//! * The panel's own integral: zero for the doublet (flat panel), subdivided for the source.

use super::facet::mode_velocity;
use crate::kernel::{self, KPanel};
use crate::mesh::normals::{crease_vertices, solve5, CREASE_DEG};
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Panels nearer than this many diameters are integrated by subdivision.
pub const NEAR_RATIO: f64 = 2.5;
/// Subdivision levels of a fan triangle in the near field (`4^L` sub-triangles).
pub const SUB_LEVELS: u32 = 1;

const INV_FOUR_PI: f64 = 1.0 / (4.0 * std::f64::consts::PI);

/// The quadratic reconstruction of one mode's potential on one panel.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quadratic {
    /// In-plane gradient, 1/m per unit potential.
    pub g: DVec3,
    /// In-plane Hessian as a symmetric 3x3 matrix (rows), 1/m^2.
    pub h: [DVec3; 3],
}

impl Quadratic {
    /// `g . xi + 1/2 xi^T H xi`.
    #[inline]
    pub fn deviation(&self, xi: DVec3) -> f64 {
        self.g.dot(xi)
            + 0.5
                * xi.dot(DVec3::new(
                    self.h[0].dot(xi),
                    self.h[1].dot(xi),
                    self.h[2].dot(xi),
                ))
    }

    /// `H : M` for a symmetric `M` given by rows.
    #[inline]
    fn h_dot(&self, m: &[DVec3; 3]) -> f64 {
        self.h[0].dot(m[0]) + self.h[1].dot(m[1]) + self.h[2].dot(m[2])
    }
}

/// Per-panel geometry of the correction.
struct PanelData {
    c: DVec3,
    n: DVec3,
    d: f64,
    /// Second moment `integral xi xi^T dS` (rows).
    m2: [DVec3; 3],
    /// Sub-triangles of the near-field rule: vertices.
    subs: Vec<[DVec3; 3]>,
}

fn mat_vec(m: &[DVec3; 3], v: DVec3) -> DVec3 {
    DVec3::new(m[0].dot(v), m[1].dot(v), m[2].dot(v))
}

fn panel_data(mesh: &Mesh, k: usize) -> PanelData {
    let p = &mesh.panels[k];
    let (q, nn) = projected_points(mesh, k);
    let c = p.centroid;
    let m2 = second_moment(&q[..nn], c);
    let mut subs = Vec::new();
    let s = 1usize << SUB_LEVELS;
    for t in 1..nn - 1 {
        let (a, b, cc) = (q[0], q[t], q[t + 1]);
        let at = |i: usize, j: usize| {
            a + (b - a) * (i as f64 / s as f64) + (cc - a) * (j as f64 / s as f64)
        };
        for i in 0..s {
            for j in 0..s - i {
                subs.push([at(i, j), at(i + 1, j), at(i, j + 1)]);
                if i + j + 1 < s {
                    subs.push([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
        }
    }
    PanelData {
        c,
        n: p.normal,
        d: p.diameter,
        m2,
        subs,
    }
}

/// The least-squares quadratic reconstructions (six modes) of the panel values `phi`.
pub fn reconstruct(mesh: &Mesh, phi: &[[f64; 6]]) -> Vec<[Quadratic; 6]> {
    let by_vertex = mesh.vertex_panels();
    let cos_crease = CREASE_DEG.to_radians().cos();
    let crease_vertex = crease_vertices(mesh);
    (0..mesh.len())
        .into_par_iter()
        .map(|k| {
            let p = &mesh.panels[k];
            let mut nb: Vec<usize> = Vec::new();
            for &v in p.node_slice() {
                for &b in &by_vertex[v] {
                    // Across a crease (an edge-adjacent pair at more than CREASE_DEG) the
                    // potential is not smooth; vertex neighbours at such angles on a smooth
                    // surface (the many triangles at a pole) are kept.
                    let smooth =
                        !crease_vertex[v] || mesh.panels[b].normal.dot(p.normal) >= cos_crease;
                    if b != k && smooth && !nb.contains(&b) {
                        nb.push(b);
                    }
                }
            }
            let e1 = p.normal.any_orthonormal_vector();
            let e2 = p.normal.cross(e1);
            let mut m = [[[0.0f64; 6]; 5]; 6];
            for &b in &nb {
                let d = mesh.panels[b].centroid - p.centroid;
                let (x, y) = (d.dot(e1), d.dot(e2));
                let basis = [x, y, 0.5 * x * x, x * y, 0.5 * y * y];
                for (mode, mm) in m.iter_mut().enumerate() {
                    let z = phi[b][mode] - phi[k][mode];
                    for i in 0..5 {
                        for j in 0..5 {
                            mm[i][j] += basis[i] * basis[j];
                        }
                        mm[i][5] += basis[i] * z;
                    }
                }
            }
            std::array::from_fn(
                |mode| match (nb.len() >= 5).then(|| solve5(m[mode])).flatten() {
                    Some(u) => {
                        let (h11, h12, h22) = (u[2], u[3], u[4]);
                        // H = h11 e1 e1^T + h12 (e1 e2^T + e2 e1^T) + h22 e2 e2^T.
                        let col = |v: DVec3| {
                            e1 * (h11 * e1.dot(v) + h12 * e2.dot(v))
                                + e2 * (h12 * e1.dot(v) + h22 * e2.dot(v))
                        };
                        let hx = col(DVec3::X);
                        let hy = col(DVec3::Y);
                        let hz = col(DVec3::Z);
                        Quadratic {
                            g: e1 * u[0] + e2 * u[1],
                            h: [
                                DVec3::new(hx.x, hy.x, hz.x),
                                DVec3::new(hx.y, hy.y, hz.y),
                                DVec3::new(hx.z, hy.z, hz.z),
                            ],
                        }
                    }
                    None => Quadratic::default(),
                },
            )
        })
        .collect()
}

/// The defect `r` (module docs) of the potentials `phi` (per panel, six modes). The linear
/// part of the rotational normal velocity does not depend on the reference point.
pub fn defect(mesh: &Mesh, phi: &[[f64; 6]]) -> Vec<[f64; 6]> {
    let all: Vec<usize> = (0..mesh.len()).collect();
    defect_rows(mesh, phi, &all)
}

/// The defect of [`defect`] at the collocation points of the panels `rows` only (in that
/// order): the reconstruction and the far-field coefficients are built for the whole mesh
/// (`O(n)`), then each row is one `O(n)` sweep, so `k` rows cost `O(k n)` instead of `O(n^2)`.
/// The block-circulant direct method ([`super::cyclic`]) evaluates the representative of
/// each orbit only. Each row is the same computation as in [`defect`].
///
/// # Panics
/// If an index in `rows` is not a panel of `mesh`, or `phi` has fewer entries than panels
/// (callers pass their own ranges).
pub fn defect_rows(mesh: &Mesh, phi: &[[f64; 6]], rows: &[usize]) -> Vec<[f64; 6]> {
    let rec = reconstruct(mesh, phi);
    let pd: Vec<PanelData> = (0..mesh.len())
        .into_par_iter()
        .map(|k| panel_data(mesh, k))
        .collect();
    // a_j = n_j x e for the rotational modes.
    let a: Vec<[DVec3; 3]> = pd
        .iter()
        .map(|p| {
            [
                p.n.cross(DVec3::X),
                p.n.cross(DVec3::Y),
                p.n.cross(DVec3::Z),
            ]
        })
        .collect();
    let table = FarDefect::new(&pd, &rec, &a);
    let n = mesh.len();
    let near2: Vec<f64> = pd
        .iter()
        .map(|p| NEAR_RATIO * NEAR_RATIO * p.d * p.d)
        .collect();
    rows.par_iter()
        .map(|&i| {
            let x = pd[i].c;
            let p1 = table.sweep(x, 0, i);
            let p2 = table.sweep(x, i + 1, n);
            let mut r: [f64; 6] = std::array::from_fn(|m| p1[m] + p2[m]);
            // Near panels (and the panel itself): the far-field terms out, the subdivided in.
            for j in 0..n {
                let (dx, dy, dz) = (
                    table.c[0][j] - x.x,
                    table.c[1][j] - x.y,
                    table.c[2][j] - x.z,
                );
                if dx * dx + dy * dy + dz * dz < near2[j] {
                    let pj = &pd[j];
                    if j != i {
                        let t = table.sweep(x, j, j + 1);
                        for m in 0..6 {
                            r[m] -= t[m];
                        }
                    }
                    near_defect(i == j, x, pj, &rec[j], &a[j], &mut r);
                }
            }
            r
        })
        .collect()
}

/// The far-field coefficients of all panels as structure-of-arrays: per panel `j` the
/// centroid `c`, normal `n`, and for the modes `1/2 H : M`, `(M g) . n`, `M g` (six) and `M a`
/// (three), so that the second-moment terms of [`defect`] at a point `x`,
/// `K(c) 1/2 H : M + grad_y K(c) . (M g) - grad_y G(c) . (M a)`, with
/// `K = (c - x) . n / (4 pi r^3)`, `grad_y K = (n - 3 ((c - x) . n)(c - x) / r^2) / (4 pi r^3)`,
/// `grad_y G = (c - x) / (4 pi r^3)`, are one branch-free sweep.
struct FarDefect {
    c: [Vec<f64>; 3],
    n: [Vec<f64>; 3],
    hm: [Vec<f64>; 6],
    mgn: [Vec<f64>; 6],
    mg: [[Vec<f64>; 3]; 6],
    ma: [[Vec<f64>; 3]; 3],
}

impl FarDefect {
    fn new(pd: &[PanelData], rec: &[[Quadratic; 6]], a: &[[DVec3; 3]]) -> FarDefect {
        let col = |f: &dyn Fn(usize) -> f64| (0..pd.len()).map(f).collect::<Vec<f64>>();
        let mgv = |j: usize, m: usize| mat_vec(&pd[j].m2, rec[j][m].g);
        FarDefect {
            c: std::array::from_fn(|k| col(&|j| pd[j].c[k])),
            n: std::array::from_fn(|k| col(&|j| pd[j].n[k])),
            hm: std::array::from_fn(|m| col(&|j| 0.5 * rec[j][m].h_dot(&pd[j].m2))),
            mgn: std::array::from_fn(|m| col(&|j| mgv(j, m).dot(pd[j].n))),
            mg: std::array::from_fn(|m| std::array::from_fn(|k| col(&|j| mgv(j, m)[k]))),
            ma: std::array::from_fn(|m| {
                std::array::from_fn(|k| col(&|j| mat_vec(&pd[j].m2, a[j][m])[k]))
            }),
        }
    }

    /// The far-field terms of panels `lo..hi` at `x` (none of them at `x`). Compiled twice
    /// (baseline and AVX2+FMA, chosen at run time), like the assembly's sweep.
    fn sweep(&self, x: DVec3, lo: usize, hi: usize) -> [f64; 6] {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports the features enabled on `sweep_avx2`.
                return unsafe { self.sweep_avx2(x, lo, hi) };
            }
        }
        self.sweep_body(x, lo, hi)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn sweep_avx2(&self, x: DVec3, lo: usize, hi: usize) -> [f64; 6] {
        self.sweep_body(x, lo, hi)
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // structure-of-arrays indexed by j
    fn sweep_body(&self, x: DVec3, lo: usize, hi: usize) -> [f64; 6] {
        // Equal-length slices: no bounds checks in the loop.
        let len = hi - lo;
        let c: [&[f64]; 3] = std::array::from_fn(|k| &self.c[k][lo..hi]);
        let nn: [&[f64]; 3] = std::array::from_fn(|k| &self.n[k][lo..hi]);
        let hm: [&[f64]; 6] = std::array::from_fn(|m| &self.hm[m][lo..hi]);
        let mgn: [&[f64]; 6] = std::array::from_fn(|m| &self.mgn[m][lo..hi]);
        let mg: [[&[f64]; 3]; 6] =
            std::array::from_fn(|m| std::array::from_fn(|k| &self.mg[m][k][lo..hi]));
        let ma: [[&[f64]; 3]; 3] =
            std::array::from_fn(|m| std::array::from_fn(|k| &self.ma[m][k][lo..hi]));
        let mut acc = [0.0f64; 6];
        for j in 0..len {
            let (rx, ry, rz) = (c[0][j] - x.x, c[1][j] - x.y, c[2][j] - x.z);
            let inv2 = 1.0 / (rx * rx + ry * ry + rz * rz);
            let inv3 = inv2 * inv2.sqrt() * INV_FOUR_PI;
            let rn = rx * nn[0][j] + ry * nn[1][j] + rz * nn[2][j];
            let t = 3.0 * rn * inv2;
            for m in 0..6 {
                let mgr = mg[m][0][j] * rx + mg[m][1][j] * ry + mg[m][2][j] * rz;
                acc[m] += inv3 * (hm[m][j] * rn + mgn[m][j] - t * mgr);
            }
            for m in 0..3 {
                acc[3 + m] -= inv3 * (ma[m][0][j] * rx + ma[m][1][j] * ry + ma[m][2][j] * rz);
            }
        }
        acc
    }
}

/// The near-field part of the defect of panel `pj` at `x` by subdivision (module docs);
/// `own`: `x` is the panel's own centroid (no doublet term on a flat panel).
fn near_defect(
    own: bool,
    x: DVec3,
    pj: &PanelData,
    rec: &[Quadratic; 6],
    a: &[DVec3; 3],
    r: &mut [f64; 6],
) {
    for sub in &pj.subs {
        let cs = (sub[0] + sub[1] + sub[2]) / 3.0;
        let xi = cs - pj.c;
        if !own {
            let k = kernel::triangle_solid_angle(x, sub[0], sub[1], sub[2]) * INV_FOUR_PI;
            for m in 0..6 {
                r[m] += k * rec[m].deviation(xi);
            }
        }
        // Source: one point per sub-triangle beyond two of its sizes, exact closer.
        let rs = cs - x;
        let ds2 = (sub[1] - sub[0])
            .length_squared()
            .max((sub[2] - sub[0]).length_squared())
            .max((sub[2] - sub[1]).length_squared());
        let s = if rs.length_squared() > 4.0 * ds2 {
            let area = 0.5 * (sub[1] - sub[0]).cross(sub[2] - sub[0]).length();
            -area / rs.length() * INV_FOUR_PI
        } else {
            kernel::source_potential_exact(&KPanel::from_points(sub), x)
        };
        for m in 0..3 {
            r[3 + m] -= s * a[m].dot(xi);
        }
    }
}

/// `lambda_ij = -rho sum_k [A_k phi_j n_i + 1/2 (H : M_k) n_i + g . (M_k a_ik)]` (module docs)
/// for the corrected potentials.
pub fn added_mass_reconstructed(
    mesh: &Mesh,
    phi: &[[f64; 6]],
    rho: f64,
    x_ref: DVec3,
) -> [[f64; 6]; 6] {
    let rec = reconstruct(mesh, phi);
    let mut out = [[0.0; 6]; 6];
    for (k, p) in mesh.panels.iter().enumerate() {
        let (q, nn) = projected_points(mesh, k);
        let pdk = second_moment(&q[..nn], p.centroid);
        for i in 0..6 {
            let v = mode_velocity(i, p.centroid, x_ref);
            let ni = v.dot(p.normal);
            let ai = if i < 3 {
                DVec3::ZERO
            } else {
                let mut e = DVec3::ZERO;
                e[i - 3] = 1.0;
                p.normal.cross(e)
            };
            let mai = mat_vec(&pdk, ai);
            for j in 0..6 {
                let q = &rec[k][j];
                out[i][j] -=
                    rho * (p.area * phi[k][j] * ni + 0.5 * q.h_dot(&pdk) * ni + q.g.dot(mai));
            }
        }
    }
    out
}

/// Panel `k`'s vertices projected onto its mean plane (the geometry of the kernel's integrals).
fn projected_points(mesh: &Mesh, k: usize) -> ([DVec3; 4], usize) {
    let (pts, nn) = mesh.panel_points(k);
    (crate::mesh::polygon_geometry(&pts[..nn]).1, nn)
}

/// Second moment `integral (y - c)(y - c)^T dS` (rows) of the flat polygon `q` about `c`, by a
/// fan of triangles: `A / 12 (sum p_i p_i^T + s s^T)`, `p_i` the corners relative to `c`,
/// `s = sum p_i`.
fn second_moment(q: &[DVec3], c: DVec3) -> [DVec3; 3] {
    let mut m2 = [DVec3::ZERO; 3];
    for t in 1..q.len() - 1 {
        let (a, b, cc) = (q[0], q[t], q[t + 1]);
        let (pa, pb, pc) = (a - c, b - c, cc - c);
        let area = 0.5 * (b - a).cross(cc - a).length();
        let sum = pa + pb + pc;
        for (r, row) in m2.iter_mut().enumerate() {
            *row += area / 12.0 * (pa * pa[r] + pb * pb[r] + pc * pc[r] + sum * sum[r]);
        }
    }
    m2
}
