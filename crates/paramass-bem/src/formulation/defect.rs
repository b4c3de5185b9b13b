//! Defect correction of the constant-panel direct method towards the smooth surface through
//! the mesh's vertices: the discretisation error of the piecewise-constant potential and the
//! faceting error of the flat panels, computed together and removed.
//!
//! # Why
//! The direct method with constant panels and centroid collocation
//! ([`super::Formulation::Direct`]) converges at second order, with two errors of that order and
//! opposite sign: the potential's discretisation on the panels and the faceting (the
//! polyhedron's own added mass is below the smooth body's). On a 2048-panel
//! latitude-longitude sphere they are about +0.25 % and -0.36 % of the surge value. A correction
//! towards the polyhedron (a quadratic reconstruction on the flat panels) recovers only about
//! 60 % of the first, at every resolution and on quadrilaterals and triangles alike (measured
//! against the polyhedron's own value, by subdividing its flat panels 4 and 16 times and
//! extrapolating): the polyhedron's flow is singular at every panel edge, the potential
//! growing like `r^(pi / alpha)` with `alpha = pi + theta` the fluid-side angle (Batchelor, *An
//! Introduction to Fluid Dynamics*, sec. 6.5), a kink of order `theta ~ h` that no smooth
//! reconstruction follows. The smooth body has no such edges, so the correction targets it
//! directly and the faceting is part of the defect.
//!
//! # Method (defect correction; Stetter 1978, "The defect correction principle and
//! discretization methods", *Numer. Math.* 29; Atkinson 1997, *The Numerical Solution of
//! Integral Equations of the Second Kind*, sec. 6.4)
//! * **Surface.** Each flat panel is lifted along its normal by the sagitta field `w`: zero at
//!   the vertices, the edge sagittas `s_e` of the smooth surface through them
//!   (`facet::panel_sagittas`, from the vertex normals) at the edge midpoints,
//!   interpolated by the mid-edge functions of the 6-node triangle, `4 l_a l_b`, and of the
//!   8-node quadrilateral, `(1 - u^2)(1 -+ v) / 2` and `(1 +- u)(1 - v^2) / 2` (Zienkiewicz &
//!   Taylor, *The Finite Element Method* vol. 1, sec. 8.8). This is exact for a quadratic
//!   surface. Panels along a crease keep their side's normals, so a flat face stays flat.
//! * **Potential.** It is reconstructed on each panel `j` as the quadratic
//!   `phi_j + g_j . xi + 1/2 xi^T H_j xi` (`xi = y - c_j` in the panel's plane), fitted by least
//!   squares to the values of the panels sharing a vertex with `j` on the same side of any crease
//!   ([`crate::mesh::normals::CREASE_DEG`]); with fewer than five it stays constant. It is
//!   carried to the lifted panel along the normal.
//! * **Equation.** The direct equation of the smooth surface at the lifted centroids
//!   `x~_i = c_i + w(c_i) n_i`, in the form whose constant solution is exact (as the discrete
//!   matrix's rows, `direct_row`):
//!   `phi_i + sum_j integral_Sj (phi - phi_i) K(x~_i, y) dS - sum_j integral_Sj (v . n) G dS = 0`
//!   over the lifted panels `S_j`, with the exact normal velocity `v . n` of each mode on them
//!   (`G = -1 / (4 pi r)`, `K = dG/dn_y`). Its value for the reconstruction, less the discrete
//!   equation at `c_i` (zero for the discrete solution), is the defect `r_i`; the corrected
//!   potential is `phi - A^-1 r` with the factorised matrix `A` of the discrete system (one
//!   step: a second changes the result by about 1e-3 of the correction).
//! * **Added mass.** `lambda_ij = -rho integral_S phi_j v_i . n dS` over the lifted panels: the
//!   flat panels' integral of the quadratic,
//!   `-rho sum_k [A_k phi_j n_i + 1/2 (H : M_k) n_i + g . (M_k a_ik)]`
//!   (`M_k = integral_k xi xi^T dS`; the first moment vanishes about the area centroid;
//!   `v_i . n = n_i + a_ik . xi` on a flat panel), plus the flux of `phi_j v_i` out of the gap
//!   volumes between the flat and the lifted panels, `-rho sum_k V_k g_k . v_i(c_k)`
//!   (`div v_i = 0`; `V_k = integral_k w dS = (A_k / 3) sum_e s_e` for both panel types; the
//!   side walls between neighbouring gap volumes cancel).
//!
//! # Integrals of the defect
//! * **Near panels** (centroids closer than [`NEAR_RATIO`] diameters, and the panel itself): on
//!   the lifted panel, fanned from its lifted centroid into triangles each split into `4^L`
//!   ([`SUB_LEVELS`]): a degree-4 rule (Dunavant 1985, 6 points) on the curved pieces farther
//!   than two of their sizes from `x~_i`, the exact flat-triangle integrals of the closer ones
//!   (the function at their centroid). The lifted panels of neighbours, lifted along different
//!   normals, leave slivers of order `h^3` between them; the walls of each panel's gap volume
//!   (between each straight edge and its lifted curve, 4 x 2 Gauss-Legendre points) are added
//!   so that each near panel's contribution equals the one the far rule below approximates
//!   (its gap volume's divergence integral); without them the sum would depend on where the
//!   near field ends, by the walls on its boundary. Less the discrete equation's terms of the
//!   panel, taken exact at `c_i`.
//! * **Far panels**: on the flat panel at `c_i`, the second-moment expansion of the quadratic's
//!   non-constant part, `integral q K = 1/2 (H : M) K(c) + g . (M grad_y K(c))` and
//!   `integral (a . xi) G = a . (M grad_y G(c))`; the move of the collocation point,
//!   `w_i n_i . grad_x` of the panel's one-point doublet and source terms; the gap volume as a
//!   dipole, `V_j (g_j - v(c_j)) . grad_y G(c)` (divergence theorem on the volume between the
//!   flat and the lifted panel: `div((phi - phi_i) grad G) = grad phi . grad G`,
//!   `div(v G) = v . grad G`); and where the discrete matrix used the one-point rule
//!   ([`crate::kernel::FarField::one_point`]), its error for the constant strengths,
//!   `1/2 M : grad grad` of `K` and `G` (without it the result scatters by about 5e-5 with the
//!   resolution). The next terms are `O((d/R)^2)` smaller.
//!
//! The change is of order `h^2`; what it leaves converges faster (order 2.5-4 measured, see
//! `tests/closed_accuracy.rs`). On a flat-faced body (a box) the lift is zero and the defect
//! is that of the flat panels.

use super::facet::mode_velocity;
use crate::kernel::{self, FarField, KPanel};
use crate::mesh::normals::{crease_vertices, solve5, CREASE_DEG};
use crate::mesh::{Mesh, PointGrid};
use glam::DVec3;
use rayon::prelude::*;

/// Panels nearer than this many diameters are integrated on the lifted surface.
pub const NEAR_RATIO: f64 = 2.5;
/// Subdivision levels of a fan triangle of a near panel (`4^L` pieces).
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
    area: f64,
    /// Second moment `integral xi xi^T dS` (rows).
    m2: [DVec3; 3],
}

fn mat_vec(m: &[DVec3; 3], v: DVec3) -> DVec3 {
    DVec3::new(m[0].dot(v), m[1].dot(v), m[2].dot(v))
}

fn panel_data(mesh: &Mesh, k: usize) -> PanelData {
    let p = &mesh.panels[k];
    let (q, nn) = projected_points(mesh, k);
    PanelData {
        c: p.centroid,
        n: p.normal,
        d: p.diameter,
        area: p.area,
        m2: second_moment(&q[..nn], p.centroid),
    }
}

/// What every row needs of a lifted panel: the lifted centroid, its lift and the gap volume.
#[derive(Debug, Clone, Copy)]
struct Lifted {
    xt: DVec3,
    wc: f64,
    vol: f64,
}

/// A quadrature point on a lifted panel: its position `y`, vector weight `n dS`, and the
/// row-independent parts of its integrand, the reconstruction `phi_rec` (at the flat point
/// below `y`) and the normal velocities `v . n dS` of the six modes.
#[derive(Debug, Clone, Copy)]
struct NPoint {
    y: DVec3,
    nds: DVec3,
    f: [f64; 6],
    vn: [f64; 6],
}

/// One piece of a lifted panel's fan: its flat triangle through the lifted corners with the
/// integrand at its centroid (`nds` the unit normal: per unit area), for the exact rule near
/// the collocation point, and its six points on the curved surface.
#[derive(Debug, Clone)]
struct NPiece {
    tri: [DVec3; 3],
    size2: f64,
    flat: NPoint,
    points: [NPoint; 6],
}

/// A lifted panel prepared for the near-field rules of the rows it is near to.
#[derive(Debug, Clone)]
struct NearPanel {
    pieces: Vec<NPiece>,
    walls: Vec<NPoint>,
}

/// The lift of one flat panel: projected corners, edge sagittas, centroid and normal.
struct Lift {
    q: [DVec3; 4],
    s: [f64; 4],
    nn: usize,
    c: DVec3,
    n: DVec3,
}

impl Lift {
    /// Parameters (barycentric for a triangle, `(u, v, 0)` on `[-1, 1]^2` for a
    /// quadrilateral) to the flat point and its lift.
    fn map(&self, t: [f64; 3]) -> (DVec3, f64) {
        let (q, s) = (&self.q, &self.s);
        if self.nn == 3 {
            let x = q[0] * t[0] + q[1] * t[1] + q[2] * t[2];
            let w = 4.0 * (s[0] * t[0] * t[1] + s[1] * t[1] * t[2] + s[2] * t[2] * t[0]);
            (x, w)
        } else {
            let (u, v) = (t[0], t[1]);
            let x = 0.25
                * (q[0] * ((1.0 - u) * (1.0 - v))
                    + q[1] * ((1.0 + u) * (1.0 - v))
                    + q[2] * ((1.0 + u) * (1.0 + v))
                    + q[3] * ((1.0 - u) * (1.0 + v)));
            let w = 0.5
                * (s[0] * (1.0 - u * u) * (1.0 - v)
                    + s[1] * (1.0 + u) * (1.0 - v * v)
                    + s[2] * (1.0 - u * u) * (1.0 + v)
                    + s[3] * (1.0 - u) * (1.0 - v * v));
            (x, w)
        }
    }

    fn lift(&self, t: [f64; 3]) -> DVec3 {
        let (x, w) = self.map(t);
        x + self.n * w
    }

    /// The parameters of the area centroid (Newton on the bilinear map, in the plane).
    fn centre(&self) -> [f64; 3] {
        if self.nn == 3 {
            return [1.0 / 3.0; 3];
        }
        let q = &self.q;
        let e1 = self.n.any_orthonormal_vector();
        let e2 = self.n.cross(e1);
        let (mut u, mut v) = (0.0f64, 0.0f64);
        for _ in 0..8 {
            let d = self.c - self.map([u, v, 0.0]).0;
            let xu = 0.25
                * (-(q[0] * (1.0 - v)) + q[1] * (1.0 - v) + q[2] * (1.0 + v) - q[3] * (1.0 + v));
            let xv = 0.25
                * (-(q[0] * (1.0 - u)) - q[1] * (1.0 + u) + q[2] * (1.0 + u) + q[3] * (1.0 - u));
            let (a11, a12, a21, a22) = (xu.dot(e1), xv.dot(e1), xu.dot(e2), xv.dot(e2));
            let det = a11 * a22 - a12 * a21;
            if det == 0.0 || det.is_nan() {
                break;
            }
            let (b1, b2) = (d.dot(e1), d.dot(e2));
            u += (a22 * b1 - a12 * b2) / det;
            v += (a11 * b2 - a21 * b1) / det;
        }
        [u, v, 0.0]
    }

    /// A piece of the fan with parameter corners `t`; `point(y, n dS, xi)` evaluates the
    /// integrand at `y` (flat offset `xi`).
    fn piece(&self, t: [[f64; 3]; 3], point: &impl Fn(DVec3, DVec3, DVec3) -> NPoint) -> NPiece {
        // Dunavant's degree-4 rule: weights sum to 1 over the reference triangle (area 1/2).
        const A: f64 = 0.445_948_490_915_965;
        const C: f64 = 0.091_576_213_509_771;
        const WA: f64 = 0.223_381_589_678_011;
        const WC: f64 = 0.109_951_743_655_322;
        const RULE: [([f64; 3], f64); 6] = [
            ([A, A, 1.0 - 2.0 * A], WA),
            ([A, 1.0 - 2.0 * A, A], WA),
            ([1.0 - 2.0 * A, A, A], WA),
            ([C, C, 1.0 - 2.0 * C], WC),
            ([C, 1.0 - 2.0 * C, C], WC),
            ([1.0 - 2.0 * C, C, C], WC),
        ];
        let tri = [self.lift(t[0]), self.lift(t[1]), self.lift(t[2])];
        let at = |l: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|r| t[0][r] * l[0] + t[1][r] * l[1] + t[2][r] * l[2])
        };
        let d1: [f64; 3] = std::array::from_fn(|r| t[1][r] - t[0][r]);
        let d2: [f64; 3] = std::array::from_fn(|r| t[2][r] - t[0][r]);
        // Tangents by central differences (exact for the quadratic triangle; the
        // quadrilateral's cubic terms leave 1e-8 of the step).
        let eps = 1e-4;
        let points = RULE.map(|(l, w)| {
            let tp = at(l);
            let shifted =
                |d: &[f64; 3], e: f64| -> [f64; 3] { std::array::from_fn(|r| tp[r] + e * d[r]) };
            let ya = (self.lift(shifted(&d1, eps)) - self.lift(shifted(&d1, -eps))) / (2.0 * eps);
            let yb = (self.lift(shifted(&d2, eps)) - self.lift(shifted(&d2, -eps))) / (2.0 * eps);
            let (flat, lift) = self.map(tp);
            point(
                flat + self.n * lift,
                ya.cross(yb) * (0.5 * w),
                flat - self.c,
            )
        });
        let size2 = (tri[1] - tri[0])
            .length_squared()
            .max((tri[2] - tri[0]).length_squared())
            .max((tri[2] - tri[1]).length_squared());
        let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
        NPiece {
            tri,
            size2,
            flat: point(
                (tri[0] + tri[1] + tri[2]) / 3.0,
                normal,
                self.map(at([1.0 / 3.0; 3])).0 - self.c,
            ),
            points,
        }
    }

    /// The side walls of the gap volume: between each straight edge and its lifted curve
    /// (height `4 s_e t (1 - t)` along the normal), outward weights, 4 x 2 Gauss-Legendre
    /// points per edge (`point` as for [`Lift::piece`]).
    fn walls(&self, point: &impl Fn(DVec3, DVec3, DVec3) -> NPoint) -> Vec<NPoint> {
        const T: [(f64, f64); 4] = [
            (0.069_431_844_202_973_7, 0.173_927_422_568_726_9),
            (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
            (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
            (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
        ];
        const Z: [(f64, f64); 2] = [
            (0.211_324_865_405_187_1, 0.5),
            (0.788_675_134_594_812_9, 0.5),
        ];
        let mut out = Vec::with_capacity(8 * self.nn);
        for e in 0..self.nn {
            if self.s[e] == 0.0 {
                continue;
            }
            let (a, b) = (self.q[e], self.q[(e + 1) % self.nn]);
            let outward = (b - a).cross(self.n);
            for (t, wt) in T {
                let x = a + (b - a) * t;
                let h = 4.0 * self.s[e] * t * (1.0 - t);
                for (z, wz) in Z {
                    out.push(point(
                        x + self.n * (z * h),
                        outward * (h * wt * wz),
                        x - self.c,
                    ));
                }
            }
        }
        out
    }
}

fn lift_of(mesh: &Mesh, k: usize, s: [f64; 4]) -> Lift {
    let p = &mesh.panels[k];
    let (q, nn) = projected_points(mesh, k);
    Lift {
        q,
        s,
        nn,
        c: p.centroid,
        n: p.normal,
    }
}

/// The lifted centroids, lifts and gap volumes of all panels.
fn lifted(mesh: &Mesh, sag: &[[f64; 4]]) -> Vec<Lifted> {
    (0..mesh.len())
        .into_par_iter()
        .map(|k| {
            let l = lift_of(mesh, k, sag[k]);
            let centre = l.centre();
            Lifted {
                xt: l.lift(centre),
                wc: l.map(centre).1,
                vol: super::facet::gap_volume(mesh.panels[k].area, &sag[k][..l.nn]),
            }
        })
        .collect()
}

/// Panel `k` lifted and fanned from its lifted centroid into `4^SUB_LEVELS` pieces per fan
/// triangle, with the reconstruction `phi_k + rec` and the modes' normal velocities (about
/// `x_ref`) at its points.
fn near_panel(
    mesh: &Mesh,
    k: usize,
    s: [f64; 4],
    phi: &[f64; 6],
    rec: &[Quadratic; 6],
    x_ref: DVec3,
) -> NearPanel {
    let l = lift_of(mesh, k, s);
    let nn = l.nn;
    let centre = l.centre();
    let corners: [[f64; 3]; 4] = if nn == 3 {
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0; 3]]
    } else {
        [
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ]
    };
    let point = |y: DVec3, nds: DVec3, xi: DVec3| NPoint {
        y,
        nds,
        f: std::array::from_fn(|m| phi[m] + rec[m].deviation(xi)),
        vn: std::array::from_fn(|m| mode_velocity(m, y, x_ref).dot(nds)),
    };
    let sn = 1usize << SUB_LEVELS;
    let mut pieces = Vec::with_capacity(nn * sn * sn);
    for e in 0..nn {
        let (a, b, cc) = (centre, corners[e], corners[(e + 1) % nn]);
        let at = |i: usize, j: usize| -> [f64; 3] {
            let (fi, fj) = (i as f64 / sn as f64, j as f64 / sn as f64);
            std::array::from_fn(|r| a[r] + (b[r] - a[r]) * fi + (cc[r] - a[r]) * fj)
        };
        for i in 0..sn {
            for j in 0..sn - i {
                pieces.push(l.piece([at(i, j), at(i + 1, j), at(i, j + 1)], &point));
                if i + j + 1 < sn {
                    pieces.push(l.piece([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)], &point));
                }
            }
        }
    }
    NearPanel {
        pieces,
        walls: l.walls(&point),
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

/// The defect `r` (module docs) of the potentials `phi` (per panel, six modes, rotations
/// about `x_ref`), for the discrete system assembled with `far_field`.
pub fn defect(mesh: &Mesh, phi: &[[f64; 6]], x_ref: DVec3, far_field: &FarField) -> Vec<[f64; 6]> {
    let all: Vec<usize> = (0..mesh.len()).collect();
    defect_rows(mesh, phi, &all, x_ref, far_field)
}

/// The defect of [`defect`] at the collocation points of the panels `rows` only (in that
/// order): the reconstruction, the lifted panels and the far-field coefficients are built for
/// the whole mesh (`O(n)`), then each row is one `O(n)` sweep, so `k` rows cost `O(k n)`
/// instead of `O(n^2)`. The block-circulant direct method ([`super::cyclic`]) evaluates the
/// representative of each orbit only. Each row is the same computation as in [`defect`].
///
/// # Panics
/// If an index in `rows` is not a panel of `mesh`, or `phi` has fewer entries than panels
/// (callers pass their own ranges).
pub fn defect_rows(
    mesh: &Mesh,
    phi: &[[f64; 6]],
    rows: &[usize],
    x_ref: DVec3,
    far_field: &FarField,
) -> Vec<[f64; 6]> {
    let n = mesh.len();
    let rec = reconstruct(mesh, phi);
    let pd: Vec<PanelData> = (0..n)
        .into_par_iter()
        .map(|k| panel_data(mesh, k))
        .collect();
    let sag = super::facet::panel_sagittas(mesh);
    let lp = lifted(mesh, &sag);
    let sigma: Vec<[f64; 6]> = pd
        .iter()
        .map(|p| std::array::from_fn(|m| mode_velocity(m, p.c, x_ref).dot(p.n)))
        .collect();
    let table = FarDefect::new(&pd, &rec, &lp, phi, &sigma, x_ref, far_field);
    let near2: Vec<f64> = pd
        .iter()
        .map(|p| NEAR_RATIO * NEAR_RATIO * p.d * p.d)
        .collect();
    // The near panels of each row (from a point grid), and the lifted surface of those only.
    let reach = near2.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
    let centroids: Vec<DVec3> = pd.iter().map(|p| p.c).collect();
    let grid = PointGrid::from_points(&centroids, reach.max(f64::MIN_POSITIVE));
    // In blocks of rows, so that the lifted near panels held at once stay bounded (about 20 kB
    // each) whatever the mesh's size.
    const ROWS_PER_BLOCK: usize = 2048;
    let mut out = Vec::with_capacity(rows.len());
    for rows in rows.chunks(ROWS_PER_BLOCK) {
        let near: Vec<Vec<usize>> = rows
            .par_iter()
            .map(|&i| {
                let x = pd[i].c;
                let mut v: Vec<usize> = grid
                    .near(x)
                    .filter(|&j| (centroids[j] - x).length_squared() < near2[j])
                    .collect();
                v.sort_unstable();
                v
            })
            .collect();
        let mut slot = vec![usize::MAX; n];
        let mut needed = Vec::new();
        for &j in near.iter().flatten() {
            if slot[j] == usize::MAX {
                slot[j] = needed.len();
                needed.push(j);
            }
        }
        let np: Vec<NearPanel> = needed
            .par_iter()
            .map(|&j| near_panel(mesh, j, sag[j], &phi[j], &rec[j], x_ref))
            .collect();
        let kp: Vec<KPanel> = needed.iter().map(|&j| KPanel::new(mesh, j)).collect();
        let points: Vec<RowPoint> = rows
            .iter()
            .map(|&i| RowPoint {
                x: pd[i].c,
                n: pd[i].n,
                w: lp[i].wc,
                phi: phi[i],
            })
            .collect();
        // Far terms, four rows to a pass over the panels (a row's own panel adds nothing).
        const BLOCK: usize = 4;
        let far: Vec<[f64; 6]> = points
            .par_chunks(BLOCK)
            .flat_map_iter(|p| -> Vec<[f64; 6]> {
                match p {
                    [a, b, c, d] => table.sweep([a, b, c, d], 0, n).to_vec(),
                    _ => p.iter().map(|r| table.sweep([r], 0, n)[0]).collect(),
                }
            })
            .collect();
        let block: Vec<[f64; 6]> = rows
            .par_iter()
            .zip(&near)
            .zip(points.par_iter().zip(far))
            .map(|((&i, near), (row, mut r))| {
                // Near panels (and the panel itself): the far-field terms out, the lifted panel in.
                for &j in near {
                    if j != i {
                        let [t] = table.sweep([row], j, j + 1);
                        for m in 0..6 {
                            r[m] -= t[m];
                        }
                    }
                    let s = slot[j];
                    near_terms(
                        row,
                        i == j,
                        lp[i].xt,
                        &np[s],
                        &kp[s],
                        &phi[j],
                        &sigma[j],
                        &mut r,
                    );
                }
                r
            })
            .collect();
        out.extend(block);
    }
    out
}

/// The collocation point of a row of the defect: the flat centroid, its normal and lift, and
/// the potentials there.
struct RowPoint {
    x: DVec3,
    n: DVec3,
    w: f64,
    phi: [f64; 6],
}

/// The near-field terms (module docs) of one lifted panel `np` (flat panel `kp`, centroid
/// values `phi`, normal velocities `sigma`) for the row at `row` (lifted point `xt`; `own`:
/// the panel is the row's own): its gap walls and pieces, `(phi_rec - phi_x) K dS -
/// (v . n) G dS`, less the discrete equation's exact constant-strength terms at `row.x`.
#[allow(clippy::too_many_arguments)]
fn near_terms(
    row: &RowPoint,
    own: bool,
    xt: DVec3,
    np: &NearPanel,
    kp: &KPanel,
    phi: &[f64; 6],
    sigma: &[f64; 6],
    r: &mut [f64; 6],
) {
    let px = &row.phi;
    let point = |p: &NPoint, r: &mut [f64; 6]| {
        let d = p.y - xt;
        let r2 = d.length_squared();
        let rl = r2.sqrt();
        let k = d.dot(p.nds) / (r2 * rl) * INV_FOUR_PI;
        let g = -INV_FOUR_PI / rl;
        for m in 0..6 {
            r[m] += k * (p.f[m] - px[m]) - g * p.vn[m];
        }
    };
    for p in &np.walls {
        point(p, r);
    }
    for piece in &np.pieces {
        if (piece.flat.y - xt).length_squared() >= 4.0 * piece.size2 {
            for p in &piece.points {
                point(p, r);
            }
            continue;
        }
        // Close to the collocation point: exact flat-triangle integrals, the function at the
        // piece's centroid (a piece with `xt` as a corner has no doublet term).
        let t = &piece.tri;
        let om = kernel::triangle_solid_angle(xt, t[0], t[1], t[2]) * INV_FOUR_PI;
        let sp = kernel::source_potential_exact(&KPanel::from_points(t), xt);
        for m in 0..6 {
            r[m] += om * (piece.flat.f[m] - px[m]) - sp * piece.flat.vn[m];
        }
    }
    // Less the discrete equation's constant-strength terms of the flat panel at `row.x`.
    let d = if own {
        0.0
    } else {
        kernel::doublet_potential_exact(kp, row.x)
    };
    let s = kernel::source_potential_exact(kp, row.x);
    for m in 0..6 {
        r[m] += -d * (phi[m] - px[m]) + s * sigma[m];
    }
}

/// The far-field coefficients of all panels as structure-of-arrays (module docs): per panel
/// `j` the centroid `c`, normal `n`, area, potentials and normal velocities; for the modes
/// `1/2 H : M`, `(M g) . n`, `M g` (six) and `M a` (three); the gap dipoles
/// `V (g - v(c))` (six); the second moment's trace and entries and the squared distance from
/// which the discrete matrix used the one-point rule. So that all far terms at a point are
/// one branch-free sweep: with `r = c - x`,
/// `K(c) 1/2 H : M + grad_y K(c) . (M g) - grad_y G(c) . (M a)`
/// `+ w_x n_x . grad_x [(phi_j - phi_x) A K - sigma A G] + V (g - v) . grad_y G`
/// `+ [one point] 1/2 [(phi_j - phi_x) M : grad grad K - sigma M : grad grad G]`,
/// `K = r . n / (4 pi r^3)`, `grad_y K = (n - 3 (r . n) r / r^2) / (4 pi r^3)`,
/// `grad_y G = r / (4 pi r^3)`, `M : grad grad G = (tr M - 3 r.M r / r^2) / (4 pi r^3)`,
/// `M : grad grad K = (r . n)(15 r.M r / r^2 - 3 tr M) / (4 pi r^5)` (`M n = 0`).
struct FarDefect {
    c: [Vec<f64>; 3],
    n: [Vec<f64>; 3],
    area: Vec<f64>,
    phi: [Vec<f64>; 6],
    sig: [Vec<f64>; 6],
    hm: [Vec<f64>; 6],
    mgn: [Vec<f64>; 6],
    mg: [[Vec<f64>; 3]; 6],
    ma: [[Vec<f64>; 3]; 3],
    dip: [[Vec<f64>; 3]; 6],
    mtr: Vec<f64>,
    /// Second moment entries xx, xy, xz, yy, yz, zz.
    m2: [Vec<f64>; 6],
    far1: Vec<f64>,
}

impl FarDefect {
    #[allow(clippy::too_many_arguments)]
    fn new(
        pd: &[PanelData],
        rec: &[[Quadratic; 6]],
        lp: &[Lifted],
        phi: &[[f64; 6]],
        sigma: &[[f64; 6]],
        x_ref: DVec3,
        ff: &FarField,
    ) -> FarDefect {
        let col = |f: &dyn Fn(usize) -> f64| (0..pd.len()).map(f).collect::<Vec<f64>>();
        let mgv = |j: usize, m: usize| mat_vec(&pd[j].m2, rec[j][m].g);
        let a = |j: usize, m: usize| pd[j].n.cross(DVec3::AXES[m]);
        let dip = |j: usize, m: usize| lp[j].vol * (rec[j][m].g - mode_velocity(m, pd[j].c, x_ref));
        const IDX: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        FarDefect {
            c: std::array::from_fn(|k| col(&|j| pd[j].c[k])),
            n: std::array::from_fn(|k| col(&|j| pd[j].n[k])),
            area: col(&|j| pd[j].area),
            phi: std::array::from_fn(|m| col(&|j| phi[j][m])),
            sig: std::array::from_fn(|m| col(&|j| sigma[j][m])),
            hm: std::array::from_fn(|m| col(&|j| 0.5 * rec[j][m].h_dot(&pd[j].m2))),
            mgn: std::array::from_fn(|m| col(&|j| mgv(j, m).dot(pd[j].n))),
            mg: std::array::from_fn(|m| std::array::from_fn(|k| col(&|j| mgv(j, m)[k]))),
            ma: std::array::from_fn(|m| {
                std::array::from_fn(|k| col(&|j| mat_vec(&pd[j].m2, a(j, m))[k]))
            }),
            dip: std::array::from_fn(|m| std::array::from_fn(|k| col(&|j| dip(j, m)[k]))),
            mtr: col(&|j| pd[j].m2[0].x + pd[j].m2[1].y + pd[j].m2[2].z),
            m2: std::array::from_fn(|e| col(&|j| pd[j].m2[IDX[e].0][IDX[e].1])),
            far1: col(&|j| (ff.one_point * pd[j].d).powi(2)),
        }
    }

    /// The far-field terms of panels `lo..hi` at each of the row points (a panel at a row's
    /// point adds nothing). `R` rows share one pass over the panels' data. Compiled twice
    /// (baseline and AVX2+FMA, chosen at run time), like the assembly's sweep.
    fn sweep<const R: usize>(&self, rows: [&RowPoint; R], lo: usize, hi: usize) -> [[f64; 6]; R] {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports the features enabled on `sweep_avx2`.
                return unsafe { self.sweep_avx2(rows, lo, hi) };
            }
        }
        self.sweep_body(rows, lo, hi)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn sweep_avx2<const R: usize>(
        &self,
        rows: [&RowPoint; R],
        lo: usize,
        hi: usize,
    ) -> [[f64; 6]; R] {
        self.sweep_body(rows, lo, hi)
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // structure-of-arrays indexed by j
    fn sweep_body<const R: usize>(
        &self,
        rows: [&RowPoint; R],
        lo: usize,
        hi: usize,
    ) -> [[f64; 6]; R] {
        // Equal-length slices: no bounds checks in the loop.
        let len = hi - lo;
        fn s(v: &[f64], lo: usize, hi: usize) -> &[f64] {
            &v[lo..hi]
        }
        let c: [&[f64]; 3] = std::array::from_fn(|k| s(&self.c[k], lo, hi));
        let nn: [&[f64]; 3] = std::array::from_fn(|k| s(&self.n[k], lo, hi));
        let area = s(&self.area, lo, hi);
        let phi: [&[f64]; 6] = std::array::from_fn(|m| s(&self.phi[m], lo, hi));
        let sig: [&[f64]; 6] = std::array::from_fn(|m| s(&self.sig[m], lo, hi));
        let hm: [&[f64]; 6] = std::array::from_fn(|m| s(&self.hm[m], lo, hi));
        let mgn: [&[f64]; 6] = std::array::from_fn(|m| s(&self.mgn[m], lo, hi));
        let mg: [[&[f64]; 3]; 6] =
            std::array::from_fn(|m| std::array::from_fn(|k| s(&self.mg[m][k], lo, hi)));
        let ma: [[&[f64]; 3]; 3] =
            std::array::from_fn(|m| std::array::from_fn(|k| s(&self.ma[m][k], lo, hi)));
        let dip: [[&[f64]; 3]; 6] =
            std::array::from_fn(|m| std::array::from_fn(|k| s(&self.dip[m][k], lo, hi)));
        let mtr = s(&self.mtr, lo, hi);
        let m2: [&[f64]; 6] = std::array::from_fn(|e| s(&self.m2[e], lo, hi));
        let far1 = s(&self.far1, lo, hi);
        // The rows as lanes (the same operations on each, which the compiler can vectorise).
        let lane =
            |f: &dyn Fn(&RowPoint) -> f64| -> [f64; R] { std::array::from_fn(|l| f(rows[l])) };
        let (xx, xy, xz) = (lane(&|r| r.x.x), lane(&|r| r.x.y), lane(&|r| r.x.z));
        let (nxx, nxy, nxz) = (lane(&|r| r.n.x), lane(&|r| r.n.y), lane(&|r| r.n.z));
        let w = lane(&|r| r.w);
        let px: [[f64; R]; 6] = std::array::from_fn(|m| lane(&|r| r.phi[m]));
        let mut acc = [[0.0f64; R]; 6];
        for j in 0..len {
            let (cx, cy, cz) = (c[0][j], c[1][j], c[2][j]);
            let (njx, njy, njz) = (nn[0][j], nn[1][j], nn[2][j]);
            let mut rx = [0.0; R];
            let mut ry = [0.0; R];
            let mut rz = [0.0; R];
            let mut inv2 = [0.0; R];
            let mut inv3 = [0.0; R];
            let mut rn = [0.0; R];
            let mut t = [0.0; R];
            let mut dk = [0.0; R];
            let mut dg = [0.0; R];
            for l in 0..R {
                rx[l] = cx - xx[l];
                ry[l] = cy - xy[l];
                rz[l] = cz - xz[l];
                let r2 = rx[l] * rx[l] + ry[l] * ry[l] + rz[l] * rz[l];
                inv2[l] = if r2 > 0.0 { 1.0 / r2 } else { 0.0 };
                inv3[l] = inv2[l] * inv2[l].sqrt() * INV_FOUR_PI;
                rn[l] = rx[l] * njx + ry[l] * njy + rz[l] * njz;
                t[l] = 3.0 * rn[l] * inv2[l];
                // The collocation point's move: n_x . grad_x K and n_x . grad_x G (times -1).
                let rnx = rx[l] * nxx[l] + ry[l] * nxy[l] + rz[l] * nxz[l];
                let nxn = nxx[l] * njx + nxy[l] * njy + nxz[l] * njz;
                dk[l] = w[l] * area[j] * inv3[l] * (t[l] * rnx - nxn);
                dg[l] = w[l] * area[j] * inv3[l] * rnx;
                // The one-point rule's error for the constant strengths, where it was used.
                let rmr = m2[0][j] * rx[l] * rx[l]
                    + m2[3][j] * ry[l] * ry[l]
                    + m2[5][j] * rz[l] * rz[l]
                    + 2.0
                        * (m2[1][j] * rx[l] * ry[l]
                            + m2[2][j] * rx[l] * rz[l]
                            + m2[4][j] * ry[l] * rz[l]);
                let one = if r2 >= far1[j] { 0.5 * inv3[l] } else { 0.0 };
                dk[l] += one * rn[l] * inv2[l] * (15.0 * rmr * inv2[l] - 3.0 * mtr[j]);
                dg[l] -= one * (mtr[j] - 3.0 * rmr * inv2[l]);
            }
            for m in 0..6 {
                let (hmj, mgnj, phj, sgj) = (hm[m][j], mgn[m][j], phi[m][j], sig[m][j]);
                let (g0, g1, g2) = (mg[m][0][j], mg[m][1][j], mg[m][2][j]);
                let (d0, d1, d2) = (dip[m][0][j], dip[m][1][j], dip[m][2][j]);
                for l in 0..R {
                    let mgr = g0 * rx[l] + g1 * ry[l] + g2 * rz[l];
                    let dr = d0 * rx[l] + d1 * ry[l] + d2 * rz[l];
                    acc[m][l] += inv3[l] * (hmj * rn[l] + mgnj - t[l] * mgr + dr)
                        + dk[l] * (phj - px[m][l])
                        + dg[l] * sgj;
                }
            }
            for m in 0..3 {
                let (a0, a1, a2) = (ma[m][0][j], ma[m][1][j], ma[m][2][j]);
                for l in 0..R {
                    acc[3 + m][l] -= inv3[l] * (a0 * rx[l] + a1 * ry[l] + a2 * rz[l]);
                }
            }
        }
        std::array::from_fn(|l| std::array::from_fn(|m| acc[m][l]))
    }
}

/// The added mass of the corrected potentials on the smooth surface (module docs), in two
/// parts: the flat panels' integral of the quadratic reconstruction,
/// `-rho sum_k [A_k phi_j n_i + 1/2 (H : M_k) n_i + g . (M_k a_ik)]`, and the flux out of the
/// gap volumes, `-rho sum_k V_k g_k^(j) . v_i(c_k)` (`V_k` from the panel sagittas `sag`,
/// [`super::facet::panel_sagittas`]). `lambda_ij` is their sum.
pub fn added_mass_smooth(
    mesh: &Mesh,
    phi: &[[f64; 6]],
    rho: f64,
    x_ref: DVec3,
    sag: &[[f64; 4]],
) -> ([[f64; 6]; 6], [[f64; 6]; 6]) {
    let rec = reconstruct(mesh, phi);
    let mut flat = [[0.0; 6]; 6];
    let mut gap = [[0.0; 6]; 6];
    for (k, p) in mesh.panels.iter().enumerate() {
        let (q, nn) = projected_points(mesh, k);
        let pdk = second_moment(&q[..nn], p.centroid);
        let vol = super::facet::gap_volume(p.area, &sag[k][..nn]);
        for i in 0..6 {
            let v = mode_velocity(i, p.centroid, x_ref);
            let ni = v.dot(p.normal);
            let ai = if i < 3 {
                DVec3::ZERO
            } else {
                p.normal.cross(DVec3::AXES[i - 3])
            };
            let mai = mat_vec(&pdk, ai);
            for j in 0..6 {
                let q = &rec[k][j];
                flat[i][j] -=
                    rho * (p.area * phi[k][j] * ni + 0.5 * q.h_dot(&pdk) * ni + q.g.dot(mai));
                gap[i][j] -= rho * vol * q.g.dot(v);
            }
        }
    }
    (flat, gap)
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
