//! Open shells by a Galerkin doublet sheet: the hypersingular operator in Maue's form with
//! continuous piecewise-linear densities, optionally weighted by the square root of the distance
//! to the free edges.
//!
//! # Formulation
//! Unknown: the potential jump `mu = phi+ - phi-` across the sheet `S` (normal `n` from the - to
//! the + side), vanishing on the free edges. The doublet-sheet potential has the normal velocity
//! `d phi / dn = -W mu` on `S`, where `W` is the hypersingular operator of the Laplace equation;
//! for densities that vanish on the boundary of `S` its bilinear form is Maue's
//! (Maue 1949; Nedelec 1982; Steinbach, *Numerical Approximation Methods for Elliptic Boundary
//! Value Problems*, 2008, thm. 6.17):
//!
//! `<W mu, v> = 1/(4 pi) int_S int_S curl_S mu(x) . curl_S v(y) / |x - y| dS_y dS_x`,
//! `curl_S u = n x grad_S u`.
//!
//! For each rigid-body mode `j` with Neumann data `g_j` (generalised normal, docs/physics.md
//! section 3) the Galerkin problem is: find `mu_h` in `V_h` with `<W mu_h, v> = -<g_j, v>` for all
//! `v` in `V_h`. With `b_j = -<g_j, basis>` and `A = <W basis, basis>`, `A c_j = b_j` and
//! `lambda_kj = -rho int mu_j g_k = rho b_k . c_j = rho b_k^T A^-1 b_j`: symmetric positive
//! (semi)definite by construction. Because the conforming Galerkin solution minimises the energy
//! over `V_h`, every diagonal entry is a lower bound of the exact one and grows when `V_h` grows
//! (the energy bound; Steinbach sec. 8.1).
//!
//! # Spaces
//! - [`Basis::Linear`]: continuous piecewise linear on triangles (quads split in two), zero on
//!   free edges (unknowns at the interior vertices). The density behaves like `sqrt(d)` at a free
//!   edge (`d` the distance to it), which limits the energy error to first order in the edge
//!   panel size on uniform meshes (Stephan 1987).
//! - [`Basis::EdgeWeighted`] (default): `mu_h = w P`, `P` continuous piecewise linear with
//!   unknowns at every vertex (including the free-edge ones) and `w = sqrt(d_h)`, `d_h` the
//!   piecewise-linear interpolant of the distance of each vertex to the nearest free-edge
//!   segment. `mu / w` is smooth up to the edge for straight and curved edges, so the square-root
//!   behaviour is represented exactly (the weighted-space idea of the axisymmetric path,
//!   `axisym::sheet`, carried to 3D).
//!
//! # Quadrature
//! `curl_S (w lambda_i) = n x (lambda_i grad w + w grad lambda_i)` with
//! `grad w = grad d_h / (2 w)`: integrable `1 / sqrt(d)` singularities on free-edge triangles.
//! Every rule is a collapsed (Duffy) Gauss rule on the triangle whose two coordinates go
//! through the smoothstep map `s -> 3 s^2 - 2 s^3`: its Jacobian `6 s (1 - s)` cancels
//! square-root singularities at both ends of both coordinates and the `1/r` singularity at the
//! collapsed vertex. Near pairs: the inner integral is done per outer point on the three
//! sub-triangles joining the closest point of the inner triangle to its edges (the `1/r`
//! singularity sits on their collapsed vertex); far pairs: product rules with fewer points.
//! The inner integral only needs the three scalars `int lambda_k / (w r)` because
//! `curl_S (w lambda_l) = n x (lambda_l grad d_h / 2 + d_h grad lambda_l) / w`.

use std::f64::consts::PI;

use faer::Mat;
use glam::DVec3;
use rayon::prelude::*;

use crate::added_mass::AddedMass;
use crate::axisym::numerics::gauss_legendre;
use crate::mesh::Mesh;
use crate::open_shell::{free_edges, generalised_normal, validate_sheet, OpenShellError};
use crate::solve::spd_solve;

mod cyclic;
mod facet;

pub use cyclic::{memory_estimate_cyclic, solve_galerkin_cyclic};

/// The discrete space of the doublet density.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Basis {
    /// Continuous piecewise linear, zero on free edges.
    Linear,
    /// `sqrt(distance to the free edge)` times continuous piecewise linear.
    #[default]
    EdgeWeighted,
}

/// Quadrature orders (Gauss points per collapsed coordinate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadrature {
    /// Well-separated pairs (symmetric rule of this order on triangles away from the free
    /// edge: 2 = three points, degree 2).
    pub far: usize,
    /// Outer rule of near pairs.
    pub near_outer: usize,
    /// Inner rule of near pairs (per sub-triangle).
    pub near_inner: usize,
    /// Outer and inner rules of near pairs on triangles away from the free edge (plain Gauss;
    /// the outer one a symmetric rule for `n <= 4`).
    pub near_outer_plain: usize,
    pub near_inner_plain: usize,
    /// Pairs whose centroids are closer than this many (larger) diameters are near.
    pub near_ratio: f64,
    /// Extra points per coordinate of the far rule on triangles that touch a free edge (their
    /// integrands carry the `1 / sqrt(d)` weight).
    pub edge_extra: usize,
}

impl Default for Quadrature {
    fn default() -> Self {
        Quadrature {
            far: 2,
            near_outer: 9,
            near_inner: 9,
            near_outer_plain: 4,
            near_inner_plain: 4,
            near_ratio: 1.0,
            edge_extra: 3,
        }
    }
}

/// Options of [`solve_galerkin`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GalerkinOptions {
    /// Space of the density.
    pub basis: Basis,
    /// Quadrature.
    pub quadrature: Quadrature,
    /// Add the first-order effect of the smooth free edge through the mesh's free-edge
    /// vertices ([`RimCorrection`]; weighted basis only).
    pub rim_correction: bool,
    /// Add the first-order change from the flat triangles to the curved surface through the
    /// vertices (`facet` module; zero for a flat sheet).
    pub faceting_correction: bool,
}

impl Default for GalerkinOptions {
    fn default() -> Self {
        GalerkinOptions {
            basis: Basis::default(),
            quadrature: Quadrature::default(),
            rim_correction: true,
            faceting_correction: true,
        }
    }
}

/// The first-order change of the added mass when each straight free-edge segment of the mesh
/// is replaced by the smooth curve through the free-edge vertices.
///
/// Near a free edge the density is `mu_j = c_j(s) sqrt(d)` (`c_j = P_j` at the free-edge
/// vertices of the weighted basis). Moving the edge outwards by `dn(s)` within the sheet changes
/// the matrix by `dM_jk = (pi / 8) rho int c_j c_k dn ds` [derived: the shape derivative of
/// the sheet's energy at its edge is local, so its constant follows from the disk,
/// `d(8/3 rho a^3)/da = 8 rho a^2` with `mu = (4/pi) sqrt(a^2 - r^2)`, `c^2 = 32 a / pi^2`].
/// The curve through the vertices lies outside a chord of length `l` by `kappa t (l - t) / 2`
/// (mean `kappa l^2 / 12`), `kappa` the signed curvature of the free edge in the sheet's
/// tangent plane (geodesic curvature), from the circle through each vertex and its two
/// neighbours on the edge. Vertices where the edge turns by more than
/// [`RIM_CORNER_DEG`] are corners of the sheet and get no curvature.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RimCorrection {
    /// The change of the 6x6 matrix.
    pub matrix: [[f64; 6]; 6],
    /// Free-edge vertices taken as corners.
    pub corners: usize,
    /// Largest turning angle of the free edge at a vertex that is not a corner, degrees.
    pub max_turn_deg: f64,
    /// Resolution of the curved free edge by its strip of triangles, per diagonal entry:
    /// `sum (pi / 8) rho c_j^2 l (kappa H)^2`, `H` the height of the triangle on each free-edge
    /// segment over that segment (the weight of [`RimCorrection::matrix`] with the chord
    /// offset replaced by `l (kappa H)^2`): the edge behaviour `c sqrt(d)` holds only within
    /// distances small against the edge's radius of curvature `1 / kappa`, so a strip wider
    /// than that is not resolved.
    pub strip: [f64; 6],
}

/// Relative floor of [`error_estimate`]: the largest error measured on flat sheets that does
/// not fall with refinement (cosine- and quadratically graded spacing overshoot by 0.03-0.05 %
/// from 500 to 3000 panels; OPEN_SHELL.md).
pub const ESTIMATE_FLOOR: f64 = 5e-4;
/// Share of the free-edge chord correction taken as its remainder in [`error_estimate`].
pub const ESTIMATE_RIM_SHARE: f64 = 0.05;
/// Share of the faceting correction taken as its remainder in [`error_estimate`].
pub const ESTIMATE_FACET_SHARE: f64 = 0.1;

/// Relative error estimate of each diagonal entry of the Galerkin result `m` (with both
/// corrections included), from the free-edge chord correction `rim` and the faceting
/// correction `faceting` (all three about the same point):
/// `e_j = ESTIMATE_FLOOR + (ESTIMATE_RIM_SHARE |rim_jj| + ESTIMATE_FACET_SHARE |faceting_jj|)
/// / |m_jj|`.
///
/// Assumptions: the corrections are first order (their remainders are a fixed share of them)
/// and the density's own error is below the floor where the rim correction is small. The
/// shares and the floor are chosen by hand, not derived, and were not refitted to the survey
/// below. Measured (2026-12-16, OPEN_SHELL.md) on the 6 sheets x 11 families of
/// `mesh::families` (seed 11) at about 500, 1000 and 3000 panels, against the exact values:
/// the estimate is >= the true error in 780 of 792 (mesh, nonzero diagonal entry) cases
/// (98.5 %; 98.9 % / 96.6 % / 100 % at the three counts), and of the 83 cases with a true
/// error above 0.05 % none is overestimated by more than 5x (largest ratio 4.9x). At about
/// 400 panels, not part of that survey: 258 of 264 covered (97.7 %), but 6 of 57 cases above
/// 0.05 % are over 5x (graded Delaunay caps, lambda22 and lambda33, up to 6.5x at 0.053-0.058 %
/// true), so the 5x bound does not hold in general. It does not see an unresolved density on
/// badly shaped triangles at a strongly curved free edge: the 4:1 elliptic disk on structured
/// triangles (tri-uniform, tri-rim, tri-graded) is the miss at 400 and 500 panels
/// (lambda66 0.41-0.95 % true, 0.15-0.16 % estimated; at 400 also lambda11, 0.14-0.16 % true
/// against 0.13 %); the 9 misses at 1000 panels are marginal (the clipped Cartesian meshes:
/// lambda11 on five sheets, lambda55/66 on the 120-degree cap; lambda11 of the 120-degree
/// quad-cosine and quad-graded caps; 0.059-0.091 % true against 0.056-0.086 % estimated).
/// An entry that vanishes (below `1e-9`
/// of the largest diagonal entry) gets 0.
pub fn error_estimate(
    m: &[[f64; 6]; 6],
    rim: &[[f64; 6]; 6],
    faceting: &[[f64; 6]; 6],
) -> [f64; 6] {
    let big = (0..6).fold(0.0f64, |a, i| a.max(m[i][i].abs()));
    std::array::from_fn(|i| {
        let v = m[i][i].abs();
        if v <= 1e-9 * big || v == 0.0 {
            return 0.0;
        }
        ESTIMATE_FLOOR
            + (ESTIMATE_RIM_SHARE * rim[i][i].abs() + ESTIMATE_FACET_SHARE * faceting[i][i].abs())
                / v
    })
}

/// The number of interior edges of a sheet mesh that the faceting correction keeps sharp
/// (creases and seams, `facet::SEAM_RATIO`), after splitting quadrilaterals as the solver does.
pub fn sheet_creases(mesh: &Mesh) -> usize {
    let (tris, _, _) = build(mesh, Basis::EdgeWeighted, None);
    facet::corner_normals(&tris, mesh.vertices.len()).1
}

/// Turning angle (degrees) above which a free-edge vertex is a corner.
pub const RIM_CORNER_DEG: f64 = 30.0;

/// Result of [`solve_galerkin`].
#[derive(Debug, Clone)]
pub struct GalerkinSolution {
    /// The 6x6 matrix about the reference point (symmetric by construction).
    pub added_mass: AddedMass,
    /// Potential jump of each mode at each panel centroid of the input mesh, m^2/s per unit
    /// velocity.
    pub doublet: Vec<[f64; 6]>,
    /// Generalised normal of each mode at each panel centroid.
    pub normal_velocity: Vec<[f64; 6]>,
    /// Unknowns of the linear system.
    pub unknowns: usize,
    /// The chord-to-curve correction of the free edges (included in `added_mass`).
    pub rim: RimCorrection,
    /// The first-order change of the matrix from the flat triangles to the curved surface
    /// through the vertices (`facet` module; included in `added_mass` when
    /// [`GalerkinOptions::faceting_correction`]).
    pub faceting: [[f64; 6]; 6],
    /// `rho E_jj`, the flat-geometry energy of each mode by the faceting quadrature (a check
    /// of that quadrature against `lambda_jj` without the rim correction).
    pub faceting_flat_energy: [f64; 6],
    /// Mesh measures that drive the error estimate.
    pub measures: MeshMeasures,
    /// Triangles after splitting quadrilaterals.
    pub triangles: usize,
    /// Free edges of the sheet.
    pub free_edges: usize,
    /// Wall times, s.
    pub assembly_time_s: f64,
    pub solve_time_s: f64,
    /// Wall time of the faceting change (`facet` module), s.
    pub faceting_time_s: f64,
    /// Estimated memory, bytes.
    pub memory_bytes: u64,
}

/// Estimated peak memory (bytes) of [`solve_galerkin`] with `unknowns` unknowns and
/// `triangles` triangles: the matrix and its LU copy (`16 n^2`) plus the per-triangle
/// quadrature data and assembly buffers.
pub fn memory_estimate(unknowns: usize, triangles: usize) -> u64 {
    let n = unknowns as u64;
    16u64
        .saturating_mul(n)
        .saturating_mul(n)
        .saturating_add(4096u64.saturating_mul(triangles as u64))
        .saturating_add(
            // per-thread assembly rows (64 triangles x 3 rows x n)
            8 * 3 * 64 * 2 * n,
        )
}

/// One flat triangle of the sheet with its geometry and basis data.
#[derive(Debug, Clone)]
struct Tri {
    v: [DVec3; 3],
    /// Unknown index of each vertex (`usize::MAX`: none).
    dof: [usize; 3],
    /// Distance of each vertex to the free edge (weighted basis), else unused.
    d: [f64; 3],
    n: DVec3,
    area: f64,
    centroid: DVec3,
    diam: f64,
    /// Surface gradients of the barycentric coordinates.
    grad: [DVec3; 3],
    /// Surface gradient of `d_h`.
    grad_d: DVec3,
    /// Source panel of the input mesh.
    panel: usize,
    /// Mesh vertex of each corner.
    vid: [usize; 3],
}

/// Quadrature data of one point of a triangle: position, the weighted surface curls of the
/// three local basis functions, and the weighted basis values (for the right-hand side).
#[derive(Debug, Clone, Copy)]
struct QPoint {
    x: DVec3,
    curl: [DVec3; 3],
    val: [f64; 3],
}

/// The smoothstep map `S(s) = 3 s^2 - 2 s^3` and its derivative.
#[inline]
fn smoothstep(s: f64) -> (f64, f64) {
    (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s))
}

/// Gauss-Legendre nodes on `[0, 1]` through the smoothstep map: `(S(s), S'(s), w)`.
struct Gauss {
    smooth: Vec<(f64, f64, f64)>,
    s: Vec<(f64, f64)>,
}

impl Gauss {
    fn new(n: usize, smooth: bool) -> Gauss {
        let s = gauss_legendre(n);
        let smooth = s
            .iter()
            .map(|&(t, w)| {
                let (u, j) = if smooth { smoothstep(t) } else { (t, 1.0) };
                (u, j, w)
            })
            .collect();
        Gauss { smooth, s }
    }
}

/// Symmetric rules for smooth integrands on a triangle (barycentric points, weights summing
/// to 1): `n = 1` centroid (degree 1), `2` three points (degree 2), `3` six points (degree 4),
/// `4` seven points (degree 5) (Dunavant, *IJNME* 21, 1985, table of rules 1, 2, 4, 5); larger
/// `n`: the collapsed Gauss rule of `n x n` points.
fn symmetric_rule(n: usize) -> Vec<([f64; 3], f64)> {
    fn orbit(out: &mut Vec<([f64; 3], f64)>, a: f64, w: f64) {
        let b = 1.0 - 2.0 * a;
        out.push(([a, a, b], w));
        out.push(([a, b, a], w));
        out.push(([b, a, a], w));
    }
    let mut out = Vec::new();
    match n {
        0 | 1 => out.push(([1.0 / 3.0; 3], 1.0)),
        2 => orbit(&mut out, 1.0 / 6.0, 1.0 / 3.0),
        3 => {
            orbit(&mut out, 0.445_948_490_915_965, 0.223_381_589_678_011);
            orbit(&mut out, 0.091_576_213_509_771, 0.109_951_743_655_322);
        }
        4 => {
            out.push(([1.0 / 3.0; 3], 0.225));
            orbit(&mut out, 0.470_142_064_105_115, 0.132_394_152_788_506);
            orbit(&mut out, 0.101_286_507_323_456, 0.125_939_180_544_827);
        }
        _ => return collapsed_rule(n, false),
    }
    out
}

/// A collapsed rule on the reference triangle: barycentric coordinates `(1 - U, U (1 - V), U V)`
/// of `(apex, b, c)` and weights summing to 1 (times the area gives the integral).
fn collapsed_rule(n: usize, smooth: bool) -> Vec<([f64; 3], f64)> {
    let g = gauss_legendre(n);
    let mut out = Vec::with_capacity(n * n);
    for &(s, ws) in &g {
        let (u, ju) = if smooth { smoothstep(s) } else { (s, 1.0) };
        for &(t, wt) in &g {
            let (v, jv) = if smooth { smoothstep(t) } else { (t, 1.0) };
            out.push(([1.0 - u, u * (1.0 - v), u * v], 2.0 * u * ju * jv * ws * wt));
        }
    }
    out
}

impl Tri {
    /// `(w, grad w)` at barycentric `l` for the given basis.
    #[inline]
    fn weight(&self, l: [f64; 3], basis: Basis) -> (f64, DVec3) {
        match basis {
            Basis::Linear => (1.0, DVec3::ZERO),
            Basis::EdgeWeighted => {
                let dh = (l[0] * self.d[0] + l[1] * self.d[1] + l[2] * self.d[2]).max(0.0);
                let w = dh.sqrt();
                if w > 0.0 {
                    (w, self.grad_d / (2.0 * w))
                } else {
                    (0.0, DVec3::ZERO)
                }
            }
        }
    }

    fn point(&self, l: [f64; 3]) -> DVec3 {
        self.v[0] * l[0] + self.v[1] * l[1] + self.v[2] * l[2]
    }

    /// True when the weight vanishes at two or more vertices or the triangle carries a
    /// singular weight (any vertex on the free edge).
    fn touches_edge(&self, basis: Basis) -> bool {
        basis == Basis::EdgeWeighted && self.d.contains(&0.0)
    }

    /// Quadrature points of this triangle: the collapsed rule from the vertex of largest `d`
    /// (smoothstep when the weight is singular here).
    fn rule(&self, n: usize, basis: Basis, smooth_always: bool, extra: usize) -> Vec<QPoint> {
        let edge = self.touches_edge(basis);
        let smooth = smooth_always || edge;
        let n = if edge { n + extra } else { n };
        let apex = (0..3)
            .max_by(|&a, &b| self.d[a].total_cmp(&self.d[b]))
            .unwrap_or(0);
        let perm = [apex, (apex + 1) % 3, (apex + 2) % 3];
        let base = if smooth {
            collapsed_rule(n, true)
        } else {
            symmetric_rule(n)
        };
        base.into_iter()
            .filter_map(|(lr, w)| {
                let mut l = [0.0; 3];
                for k in 0..3 {
                    l[perm[k]] = lr[k];
                }
                let (wt, gw) = self.weight(l, basis);
                if wt == 0.0 && basis == Basis::EdgeWeighted {
                    return None;
                }
                let a = w * self.area;
                let curl = std::array::from_fn(|i| a * self.n.cross(gw * l[i] + self.grad[i] * wt));
                let val = std::array::from_fn(|i| a * wt * l[i]);
                Some(QPoint {
                    x: self.point(l),
                    curl,
                    val,
                })
            })
            .collect()
    }

    /// Barycentric coordinates of the point of the triangle closest to `x`.
    fn closest_bary(&self, x: DVec3) -> [f64; 3] {
        // Ericson, *Real-Time Collision Detection*, sec. 5.1.5.
        let (a, b, c) = (self.v[0], self.v[1], self.v[2]);
        let ab = b - a;
        let ac = c - a;
        let ap = x - a;
        let d1 = ab.dot(ap);
        let d2 = ac.dot(ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return [1.0, 0.0, 0.0];
        }
        let bp = x - b;
        let d3 = ab.dot(bp);
        let d4 = ac.dot(bp);
        if d3 >= 0.0 && d4 <= d3 {
            return [0.0, 1.0, 0.0];
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            let v = d1 / (d1 - d3);
            return [1.0 - v, v, 0.0];
        }
        let cp = x - c;
        let d5 = ab.dot(cp);
        let d6 = ac.dot(cp);
        if d6 >= 0.0 && d5 <= d6 {
            return [0.0, 0.0, 1.0];
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            let w = d2 / (d2 - d6);
            return [1.0 - w, 0.0, w];
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            return [0.0, 1.0 - w, w];
        }
        let denom = 1.0 / (va + vb + vc);
        let v = vb * denom;
        let w = vc * denom;
        [1.0 - v - w, v, w]
    }

    /// `int_T lambda_k(y) / (w(y) |x - y|) dy` for `k = 0, 1, 2` (`w = 1` for the linear
    /// basis). The triangle is split into the sub-triangles joining the point `x*` of `T`
    /// closest to `x` with the edges of `T`; on each, `y = x* + U ((1 - V) (P - x*) + V (Q - x*))`
    /// (Duffy: the Jacobian `U` cancels `1/r` at `x*`), `U` by the smoothstep Gauss rule. In `V`
    /// the integrand peaks like `1 / sqrt(h^2 + L^2 (V - V0)^2)` when `x` is at a height `h`
    /// small against the edge length `L` above the point `V0` of the edge `P Q`: the `V`
    /// interval is split at `V0` and each part mapped by the sinh transformation
    /// (Johnston & Elliott, *IJNME* 62, 2005) composed with the smoothstep map.
    fn inner_scalars(&self, x: DVec3, gs: &(Gauss, Gauss), basis: Basis) -> [f64; 3] {
        let edge = self.touches_edge(basis);
        let g = if edge { &gs.1 } else { &gs.0 };
        let ls = self.closest_bary(x);
        let xs = self.point(ls);
        let mut out = [0.0; 3];
        let mut vrule: Vec<(f64, f64)> = Vec::with_capacity(2 * g.s.len());
        for e in 0..3 {
            let (p, q) = (e, (e + 1) % 3);
            let sub = 0.5 * (self.v[p] - xs).cross(self.v[q] - xs).length();
            if sub <= 1e-13 * self.area {
                continue;
            }
            // V rule
            let pq = self.v[q] - self.v[p];
            let len = pq.length();
            let v0 = ((x - self.v[p]).dot(pq) / (len * len)).clamp(0.0, 1.0);
            let h = (x - (self.v[p] + pq * v0)).length();
            let eps = h / len;
            vrule.clear();
            if eps < 0.25 {
                for (lo, hi) in [(0.0, v0), (v0, 1.0)] {
                    let lp = hi - lo;
                    if lp <= 1e-14 {
                        continue;
                    }
                    let e2 = eps.max(1e-12);
                    let mu = (lp / e2).asinh();
                    for &(t, jt, wt) in &g.smooth {
                        let off = e2 * (mu * t).sinh();
                        let jac = e2 * mu * (mu * t).cosh() * jt * wt;
                        let v = if lo == v0 { v0 + off } else { v0 - off };
                        vrule.push((v.clamp(0.0, 1.0), jac));
                    }
                }
            } else {
                for &(t, jt, wt) in &g.smooth {
                    vrule.push((t, jt * wt));
                }
            }
            for &(u, ju, wu) in &g.smooth {
                let wu = 2.0 * u * ju * wu * sub;
                for &(v, wv) in &vrule {
                    let mut l = [ls[0] * (1.0 - u), ls[1] * (1.0 - u), ls[2] * (1.0 - u)];
                    l[p] += u * (1.0 - v);
                    l[q] += u * v;
                    let y = self.point(l);
                    let r = (x - y).length();
                    if r == 0.0 {
                        continue;
                    }
                    let inv_w = match basis {
                        Basis::Linear => 1.0,
                        Basis::EdgeWeighted => {
                            let dh = l[0] * self.d[0] + l[1] * self.d[1] + l[2] * self.d[2];
                            if dh <= 0.0 {
                                continue;
                            }
                            1.0 / dh.sqrt()
                        }
                    };
                    let f = wu * wv * inv_w / r;
                    out[0] += f * l[0];
                    out[1] += f * l[1];
                    out[2] += f * l[2];
                }
            }
        }
        out
    }

    /// `int_T curl_S (w lambda_l)(y) / |x - y| dy` for the three local basis functions.
    fn inner_curls(&self, x: DVec3, g: &(Gauss, Gauss), basis: Basis) -> [DVec3; 3] {
        let s = self.inner_scalars(x, g, basis);
        match basis {
            Basis::Linear => {
                let i = s[0] + s[1] + s[2];
                std::array::from_fn(|l| self.n.cross(self.grad[l]) * i)
            }
            Basis::EdgeWeighted => {
                let id = self.d[0] * s[0] + self.d[1] * s[1] + self.d[2] * s[2];
                std::array::from_fn(|l| {
                    self.n.cross(self.grad_d * (0.5 * s[l]) + self.grad[l] * id)
                })
            }
        }
    }
}

/// `int_Ti int_Tj curl_k(x) . curl_l(y) / |x - y|` by the outer points of `Ti` and the
/// singular inner integral over `tj`.
#[inline(never)]
fn near_block(outer: &[QPoint], tj: &Tri, g: &(Gauss, Gauss), basis: Basis) -> [[f64; 3]; 3] {
    let mut blk = [[0.0; 3]; 3];
    for p in outer {
        let jc = tj.inner_curls(p.x, g, basis);
        for (k, row) in blk.iter_mut().enumerate() {
            for (l, v) in row.iter_mut().enumerate() {
                *v += p.curl[k].dot(jc[l]);
            }
        }
    }
    blk
}

/// The same by product rules (well-separated pairs).
#[inline(never)]
fn far_block(pi: &[QPoint], pj: &[QPoint]) -> [[f64; 3]; 3] {
    let mut blk = [[0.0; 3]; 3];
    for p in pi {
        let mut s = [DVec3::ZERO; 3];
        for q in pj {
            let inv = 1.0 / (p.x - q.x).length();
            s[0] += q.curl[0] * inv;
            s[1] += q.curl[1] * inv;
            s[2] += q.curl[2] * inv;
        }
        for (k, row) in blk.iter_mut().enumerate() {
            for (l, v) in row.iter_mut().enumerate() {
                *v += p.curl[k].dot(s[l]);
            }
        }
    }
    blk
}

/// Measures of a sheet mesh that set the size of its geometric and discretisation errors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshMeasures {
    /// Faceting of a curved sheet: the area-weighted mean of `(kappa h)^2 / 4`, `kappa` the
    /// normal curvature across each triangle's edges (dihedral angle over the distance between
    /// the centroids), `h` the triangle's diameter. For a sphere of radius `R` faceted by
    /// chords, the facets lie `kappa h^2 / 8` inside; scaling the sphere by that (`lambda ~ R^3`)
    /// gives a relative change of about `(kappa h)^2 / 4` [derived].
    pub facet: f64,
    /// Mean free-edge segment length over `sqrt(area)`.
    pub edge_h: f64,
    /// Largest ratio of the widths of neighbouring triangles across an edge next to the free
    /// edge (1 for a uniform edge strip).
    pub edge_grading: f64,
    /// Smallest angle of a triangle, degrees.
    pub min_angle_deg: f64,
    /// Interior edges kept sharp by the faceting correction (seams, `facet::SEAM_RATIO`).
    pub crease_edges: usize,
}

/// The ranges of [`MeshMeasures`] over the meshes on which [`error_estimate`] was measured
/// (the 6 sheets x 11 families of `mesh::families`, seed 11, at about 500, 1000 and 3000
/// panels; 2026-12-16): smallest triangle angle 0.38 degrees, free-edge grading up to 11.1,
/// mean free-edge segment up to 0.124 sqrt(area), faceting measure up to 0.0154. Inside them the
/// estimate covered 98.5 % of the cases; outside, it was not measured.
pub const SURVEYED: MeshMeasures = MeshMeasures {
    facet: 0.0154,
    edge_h: 0.124,
    edge_grading: 11.1,
    min_angle_deg: 0.38,
    crease_edges: 0,
};

/// What is wrong with a sheet mesh for this solver, as sentences: each measure outside the
/// range [`SURVEYED`] on which the error estimate was measured, named with its value and that
/// range. Empty for a mesh like the surveyed ones. (Orientation and degenerate panels are
/// errors of `validate_sheet`, not warnings.)
pub fn measure_warnings(m: &MeshMeasures) -> Vec<String> {
    let mut w = Vec::new();
    if m.min_angle_deg < SURVEYED.min_angle_deg {
        w.push(format!(
            "slivers: the smallest triangle angle is {:.2} deg, below the {:.2} deg of the meshes the error estimate was measured on; the estimate may not hold",
            m.min_angle_deg, SURVEYED.min_angle_deg
        ));
    }
    if m.edge_grading > SURVEYED.edge_grading {
        w.push(format!(
            "badly graded free edge: neighbouring triangles at the free edge differ in width by up to {:.1}x (the error estimate was measured up to {:.1}x); the estimate may not hold",
            m.edge_grading, SURVEYED.edge_grading
        ));
    }
    if m.edge_h > SURVEYED.edge_h {
        w.push(format!(
            "coarse free edge: its mean segment is {:.3} sqrt(area) (the error estimate was measured up to {:.3}, about 500 panels on a disk); refine the mesh, at least at the free edge",
            m.edge_h, SURVEYED.edge_h
        ));
    }
    if m.crease_edges > SURVEYED.crease_edges {
        w.push(format!(
            "creased sheet: {} interior edges where the sheet kinks (seams) are kept sharp by the faceting correction; the error estimate was measured on smooth sheets: on a 20-gore canopy the translations and tilts agreed within it under refinement, the rotation about the axis (which only the seams and bulges make) did not (2 % change from 10 800 to 23 400 panels)",
            m.crease_edges
        ));
    }
    if m.facet > SURVEYED.facet {
        w.push(format!(
            "coarsely faceted sheet: (kappa h)^2 / 4 = {:.3} on average (the error estimate was measured up to {:.4}); refine the mesh where it is curved",
            m.facet, SURVEYED.facet
        ));
    }
    w
}

fn mesh_measures(tris: &[Tri], mesh: &Mesh) -> MeshMeasures {
    use std::collections::HashMap;
    let key = |a: DVec3, b: DVec3| {
        let (ka, kb) = (
            a.to_array().map(f64::to_bits),
            b.to_array().map(f64::to_bits),
        );
        if ka <= kb {
            (ka, kb)
        } else {
            (kb, ka)
        }
    };
    let mut edges: HashMap<([u64; 3], [u64; 3]), Vec<usize>> = HashMap::new();
    let mut min_angle = 180.0f64;
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t.v[k], t.v[(k + 1) % 3]);
            edges.entry(key(a, b)).or_default().push(i);
            let c = t.v[(k + 2) % 3];
            min_angle = min_angle.min((a - c).angle_between(b - c).to_degrees());
        }
    }
    let mut kappa2 = vec![0.0; tris.len()];
    let mut cnt = vec![0usize; tris.len()];
    let mut grading = 1.0f64;
    for ts in edges.values() {
        if let [i, j] = ts[..] {
            let (ti, tj) = (&tris[i], &tris[j]);
            let dist = (ti.centroid - tj.centroid).length();
            if dist > 0.0 {
                let k = ti.n.angle_between(tj.n) / dist;
                for m in [i, j] {
                    kappa2[m] += k * k;
                    cnt[m] += 1;
                }
            }
            if ti.touches_edge(Basis::EdgeWeighted) || tj.touches_edge(Basis::EdgeWeighted) {
                let (wi, wj) = (2.0 * ti.area / ti.diam, 2.0 * tj.area / tj.diam);
                grading = grading.max(wi.max(wj) / wi.min(wj));
            }
        }
    }
    let area: f64 = tris.iter().map(|t| t.area).sum();
    let facet = tris
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let k2 = if cnt[i] > 0 {
                kappa2[i] / cnt[i] as f64
            } else {
                0.0
            };
            t.area * k2 * t.diam * t.diam / 4.0
        })
        .sum::<f64>()
        / area;
    let free = free_edges(mesh);
    let edge_len: f64 = free
        .iter()
        .map(|&(a, b)| (mesh.vertices[a] - mesh.vertices[b]).length())
        .sum::<f64>()
        / free.len().max(1) as f64;
    MeshMeasures {
        facet,
        edge_h: edge_len / area.sqrt(),
        edge_grading: grading,
        min_angle_deg: min_angle,
        crease_edges: 0,
    }
}

/// Unknown index of each of the `nv` mesh vertices (as in [`build`]; `usize::MAX`: none).
fn dofs_of_vertices(nv: usize, tris: &[Tri]) -> Vec<usize> {
    let mut dof = vec![usize::MAX; nv];
    for t in tris {
        for k in 0..3 {
            dof[t.vid[k]] = t.dof[k];
        }
    }
    dof
}

/// See [`RimCorrection`].
fn rim_correction(
    mesh: &Mesh,
    tris: &[Tri],
    dof: &[usize],
    x: &Mat<f64>,
    rho: f64,
) -> RimCorrection {
    let free = free_edges(mesh);
    let nv = mesh.vertices.len();
    let mut nbr: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for &(a, b) in &free {
        nbr[a].push(b);
        nbr[b].push(a);
    }
    // vertex normals and the centroids of the panels around each free-edge vertex
    let mut normal = vec![DVec3::ZERO; nv];
    let mut inner = vec![DVec3::ZERO; nv];
    for t in tris {
        let p = &mesh.panels[t.panel];
        for &vi in p.node_slice() {
            if !nbr[vi].is_empty() {
                normal[vi] += t.n * t.area;
                inner[vi] += t.centroid * t.area;
            }
        }
    }
    let mut out = RimCorrection::default();
    let mut kappa = vec![0.0; nv];
    for v in 0..nv {
        if nbr[v].len() != 2 {
            continue;
        }
        let n = normal[v].normalize_or_zero();
        if n == DVec3::ZERO {
            continue;
        }
        let proj = |p: DVec3| p - n * (p - mesh.vertices[v]).dot(n);
        let (a, b, c) = (
            proj(mesh.vertices[nbr[v][0]]),
            mesh.vertices[v],
            proj(mesh.vertices[nbr[v][1]]),
        );
        let (ab, bc, ac) = ((b - a).length(), (c - b).length(), (c - a).length());
        if ab * bc * ac == 0.0 {
            continue;
        }
        let turn = (b - a).angle_between(c - b).to_degrees();
        if turn > RIM_CORNER_DEG {
            out.corners += 1;
            continue;
        }
        out.max_turn_deg = out.max_turn_deg.max(turn);
        let area2 = (b - a).cross(c - a).length();
        let mut o = (c - a).cross(n).normalize_or_zero();
        if o.dot(inner[v] - b) > 0.0 {
            o = -o;
        }
        let sign = if (b - 0.5 * (a + c)).dot(o) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        kappa[v] = sign * 2.0 * area2 / (ab * bc * ac);
    }
    let mut height = std::collections::HashMap::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t.vid[k], t.vid[(k + 1) % 3]);
            let l = (t.v[(k + 1) % 3] - t.v[k]).length();
            if l > 0.0 {
                height.insert((a.min(b), a.max(b)), 2.0 * t.area / l);
            }
        }
    }
    for &(a, b) in &free {
        let (da, db) = (dof[a], dof[b]);
        if da == usize::MAX || db == usize::MAX {
            continue;
        }
        let l = (mesh.vertices[b] - mesh.vertices[a]).length();
        let w = 0.5 * (kappa[a] + kappa[b]) * l.powi(3) / 12.0 * PI / 8.0 * rho;
        for j in 0..6 {
            for k in 0..6 {
                out.matrix[j][k] += w * 0.5 * (x[(da, j)] * x[(da, k)] + x[(db, j)] * x[(db, k)]);
            }
        }
        let h = height.get(&(a.min(b), a.max(b))).copied().unwrap_or(0.0);
        let kh = 0.5 * (kappa[a].abs() + kappa[b].abs()) * h;
        for (j, s) in out.strip.iter_mut().enumerate() {
            *s += PI / 8.0 * rho * l * kh * kh * 0.5 * (x[(da, j)].powi(2) + x[(db, j)].powi(2));
        }
    }
    out
}

/// Distance from `p` to the segment `a b`.
fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).length()
}

/// Splits the panels into triangles (a quadrilateral along its shorter diagonal) and sets up
/// the basis data. Returns the triangles and the number of unknowns.
///
/// `diagonal[p]`, when given, chooses the diagonal of quadrilateral `p` instead (`0`: corners
/// 0-2, `1`: corners 1-3), so that a symmetric mesh can be split symmetrically.
fn build(mesh: &Mesh, basis: Basis, diagonal: Option<&[u8]>) -> (Vec<Tri>, usize, usize) {
    let free = free_edges(mesh);
    let nv = mesh.vertices.len();
    let mut on_edge = vec![false; nv];
    for &(a, b) in &free {
        on_edge[a] = true;
        on_edge[b] = true;
    }
    // Distance of each vertex to the nearest free-edge segment.
    let dist: Vec<f64> = match basis {
        Basis::Linear => vec![1.0; nv],
        Basis::EdgeWeighted => (0..nv)
            .into_par_iter()
            .map(|i| {
                if on_edge[i] || free.is_empty() {
                    if free.is_empty() {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    let p = mesh.vertices[i];
                    free.iter()
                        .map(|&(a, b)| segment_distance(p, mesh.vertices[a], mesh.vertices[b]))
                        .fold(f64::INFINITY, f64::min)
                }
            })
            .collect(),
    };
    let mut used = vec![false; nv];
    for p in &mesh.panels {
        for &k in p.node_slice() {
            used[k] = true;
        }
    }
    let mut dof = vec![usize::MAX; nv];
    let mut nd = 0;
    for i in 0..nv {
        let has = used[i] && (basis == Basis::EdgeWeighted || !on_edge[i]);
        if has {
            dof[i] = nd;
            nd += 1;
        }
    }
    let mut tris = Vec::new();
    for (pi, p) in mesh.panels.iter().enumerate() {
        let v = p.node_slice();
        let parts: Vec<[usize; 3]> = if v.len() == 3 {
            vec![[v[0], v[1], v[2]]]
        } else {
            let along_02 = match diagonal {
                Some(d) => d[pi] == 0,
                None => {
                    let d02 = (mesh.vertices[v[0]] - mesh.vertices[v[2]]).length();
                    let d13 = (mesh.vertices[v[1]] - mesh.vertices[v[3]]).length();
                    d02 <= d13
                }
            };
            if along_02 {
                vec![[v[0], v[1], v[2]], [v[0], v[2], v[3]]]
            } else {
                vec![[v[0], v[1], v[3]], [v[1], v[2], v[3]]]
            }
        };
        for t in parts {
            let x = [
                mesh.vertices[t[0]],
                mesh.vertices[t[1]],
                mesh.vertices[t[2]],
            ];
            let c = (x[1] - x[0]).cross(x[2] - x[0]);
            let a2 = c.length();
            if a2 <= 0.0 {
                continue;
            }
            let n = c / a2;
            let grad: [DVec3; 3] =
                std::array::from_fn(|i| n.cross(x[(i + 2) % 3] - x[(i + 1) % 3]) / a2);
            let d = [dist[t[0]], dist[t[1]], dist[t[2]]];
            let grad_d = grad[0] * d[0] + grad[1] * d[1] + grad[2] * d[2];
            let diam = (x[0] - x[1])
                .length()
                .max((x[1] - x[2]).length())
                .max((x[2] - x[0]).length());
            tris.push(Tri {
                v: x,
                dof: [dof[t[0]], dof[t[1]], dof[t[2]]],
                d,
                n,
                area: 0.5 * a2,
                centroid: (x[0] + x[1] + x[2]) / 3.0,
                diam,
                grad,
                grad_d,
                panel: pi,
                vid: t,
            });
        }
    }
    (tris, nd, free.len())
}

/// Solves the six rigid-body modes of an open sheet by the Galerkin method (module docs).
///
/// # Errors
/// [`OpenShellError::Invalid`] for a bad density, reference point or mesh (degenerate panels,
/// inconsistent orientation, no free edge with the weighted basis), [`OpenShellError::Solve`]
/// for a refused memory plan or a singular system.
pub fn solve_galerkin(
    mesh: &Mesh,
    rho: f64,
    reference_point: DVec3,
    opts: &GalerkinOptions,
    memory_limit: Option<u64>,
) -> Result<GalerkinSolution, OpenShellError> {
    let prep = Prepared::new(mesh, rho, reference_point, opts, None)?;
    let (nd, nt) = (prep.nd, prep.tris.len());
    let needed = memory_estimate(nd, nt);
    crate::solve::check_memory(
        &format!("the {nd} x {nd} Galerkin open-shell system"),
        needed,
        memory_limit,
    )?;
    let t0 = std::time::Instant::now();
    let tris = &prep.tris;
    let mut a = vec![0.0; nd * nd];
    let chunk = 64;
    for c0 in (0..nt).step_by(chunk) {
        let c1 = (c0 + chunk).min(nt);
        let rows: Vec<Vec<[f64; 3]>> = (c0..c1)
            .into_par_iter()
            .map(|i| {
                let mut row = vec![[0.0; 3]; nd];
                for (j, tj) in tris.iter().enumerate().skip(i) {
                    let blk = prep.block(i, j);
                    let half = if j == i { 0.5 } else { 1.0 };
                    for (l, &jd) in tj.dof.iter().enumerate() {
                        if jd == usize::MAX {
                            continue;
                        }
                        for (k, b) in blk.iter().enumerate() {
                            row[jd][k] += b[l] * half;
                        }
                    }
                }
                row
            })
            .collect();
        for (i, row) in (c0..c1).zip(rows) {
            for k in 0..3 {
                let id = tris[i].dof[k];
                if id == usize::MAX {
                    continue;
                }
                let dst = &mut a[id * nd..(id + 1) * nd];
                for (x, r) in dst.iter_mut().zip(&row) {
                    *x += r[k];
                }
            }
        }
    }
    // A = S + S^T: the loop above added each pair (i, j > i) once and half of each self pair.
    for i in 0..nd {
        a[i * nd + i] *= 2.0;
        for j in i + 1..nd {
            let s = a[i * nd + j] + a[j * nd + i];
            a[i * nd + j] = s;
            a[j * nd + i] = s;
        }
    }
    let b = prep.load(reference_point);
    let assembly_time_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    // Unknowns whose basis function vanishes identically (free-edge vertices of triangles
    // whose corners all lie on the free edge) get a unit diagonal and no load.
    for i in 0..nd {
        if a[i * nd + i] == 0.0 {
            a[i * nd + i] = 1.0;
        }
    }
    // A is symmetric positive definite (module docs): Cholesky.
    let x = spd_solve(a, nd, &b)?;
    let solve_time_s = t1.elapsed().as_secs_f64();
    let t2 = std::time::Instant::now();
    let (faceting, flat, creases) = facet::faceting_change(
        tris,
        mesh.vertices.len(),
        &x,
        &prep.quadrature,
        prep.basis,
        rho,
        reference_point,
        None,
    );
    let faceting_time_s = t2.elapsed().as_secs_f64();
    Ok(prep.finish(
        mesh,
        &b,
        &x,
        rho,
        reference_point,
        opts,
        (faceting, flat, creases),
        [assembly_time_s, solve_time_s, faceting_time_s],
        needed,
    ))
}

/// The triangles, unknowns and quadrature rules of a sheet, shared by the dense
/// ([`solve_galerkin`]) and the cyclic ([`solve_galerkin_cyclic`]) assembly.
struct Prepared {
    tris: Vec<Tri>,
    /// Unknowns (one per used vertex with the weighted basis).
    nd: usize,
    /// Far rule and near outer rule of each triangle.
    far: Vec<Vec<QPoint>>,
    outer: Vec<Vec<QPoint>>,
    inner_rule: (Gauss, Gauss),
    quadrature: Quadrature,
    basis: Basis,
    free_edges: usize,
}

impl Prepared {
    /// Validates the sheet, splits it into triangles (quadrilaterals along `diagonal`, see
    /// [`build`]) and sets up the quadrature.
    fn new(
        mesh: &Mesh,
        rho: f64,
        reference_point: DVec3,
        opts: &GalerkinOptions,
        diagonal: Option<&[u8]>,
    ) -> Result<Prepared, OpenShellError> {
        let report = validate_sheet(mesh, rho, reference_point)?;
        let basis = opts.basis;
        let q = opts.quadrature;
        let (tris, nd, nfree) = build(mesh, basis, diagonal);
        if nfree == 0 {
            return Err(OpenShellError::Invalid(
                "the Galerkin sheet needs an open mesh (no free edge found)".into(),
            ));
        }
        if nd == 0 {
            return Err(OpenShellError::Invalid(
                "the sheet has no interior vertex: refine the mesh".into(),
            ));
        }
        let far = tris
            .par_iter()
            .map(|t| t.rule(q.far, basis, false, q.edge_extra))
            .collect();
        let outer = tris
            .par_iter()
            .map(|t| {
                if t.touches_edge(basis) {
                    t.rule(q.near_outer, basis, true, 0)
                } else {
                    t.rule(q.near_outer_plain, basis, false, 0)
                }
            })
            .collect();
        Ok(Prepared {
            tris,
            nd,
            far,
            outer,
            inner_rule: (
                Gauss::new(q.near_inner_plain, false),
                Gauss::new(q.near_inner, true),
            ),
            quadrature: q,
            basis,
            free_edges: report.free_edges,
        })
    }

    /// `1/(4 pi) int_Ti int_Tj curl_k(x) . curl_l(y) / |x - y|`, `k` on triangle `i` and `l`
    /// on triangle `j`: the singular inner rule for near pairs, product rules for the others.
    #[inline]
    fn block(&self, i: usize, j: usize) -> [[f64; 3]; 3] {
        let (ti, tj) = (&self.tris[i], &self.tris[j]);
        let dist = (ti.centroid - tj.centroid).length();
        let size = ti.diam.max(tj.diam);
        let mut blk = if dist < self.quadrature.near_ratio * size {
            near_block(&self.outer[i], tj, &self.inner_rule, self.basis)
        } else {
            far_block(&self.far[i], &self.far[j])
        };
        let inv4pi = 1.0 / (4.0 * PI);
        for row in &mut blk {
            for v in row {
                *v *= inv4pi;
            }
        }
        blk
    }

    /// Right-hand sides `b_j = -<g_j, basis>` of the six modes (unknowns x 6).
    fn load(&self, reference_point: DVec3) -> Mat<f64> {
        let mut b = Mat::<f64>::zeros(self.nd, 6);
        for (t, pts) in self.tris.iter().zip(&self.outer) {
            for p in pts {
                let g = generalised_normal(p.x, t.n, reference_point);
                for k in 0..3 {
                    let id = t.dof[k];
                    if id == usize::MAX {
                        continue;
                    }
                    for (m, gm) in g.iter().enumerate() {
                        b[(id, m)] -= gm * p.val[k];
                    }
                }
            }
        }
        b
    }

    /// The solution from the solved coefficients `x` (unknowns x 6) of the loads `b`, the
    /// faceting change and flat energy (6 x 6, about `reference_point`), the wall times
    /// (assembly, solve, faceting) and the memory estimate.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        mesh: &Mesh,
        b: &Mat<f64>,
        x: &Mat<f64>,
        rho: f64,
        reference_point: DVec3,
        opts: &GalerkinOptions,
        (faceting, flat, creases): ([[f64; 6]; 6], [[f64; 6]; 6], usize),
        [assembly_time_s, solve_time_s, faceting_time_s]: [f64; 3],
        memory_bytes: u64,
    ) -> GalerkinSolution {
        let (tris, nd, basis) = (&self.tris, self.nd, self.basis);
        let mut m = [[0.0; 6]; 6];
        let rim = if basis == Basis::EdgeWeighted && opts.rim_correction {
            rim_correction(
                mesh,
                tris,
                &dofs_of_vertices(mesh.vertices.len(), tris),
                x,
                rho,
            )
        } else {
            RimCorrection::default()
        };
        for (r, row) in m.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                let mut s = 0.0;
                for i in 0..nd {
                    s += b[(i, r)] * x[(i, c)];
                }
                *v = rho * s
                    + rim.matrix[r][c]
                    + if opts.faceting_correction {
                        faceting[r][c]
                    } else {
                        0.0
                    };
            }
        }
        // Density at the input panels' centroids (area-weighted over their triangles).
        let mut doublet = vec![[0.0; 6]; mesh.len()];
        let mut wsum = vec![0.0; mesh.len()];
        for t in tris {
            let l = [1.0 / 3.0; 3];
            let (w, _) = t.weight(l, basis);
            for mode in 0..6 {
                let mut p = 0.0;
                for k in 0..3 {
                    if t.dof[k] != usize::MAX {
                        p += x[(t.dof[k], mode)] / 3.0;
                    }
                }
                doublet[t.panel][mode] += t.area * w * p;
            }
            wsum[t.panel] += t.area;
        }
        for (dv, ws) in doublet.iter_mut().zip(&wsum) {
            if *ws > 0.0 {
                for v in dv.iter_mut() {
                    *v /= ws;
                }
            }
        }
        let normal_velocity = mesh
            .panels
            .iter()
            .map(|p| generalised_normal(p.centroid, p.normal, reference_point))
            .collect();
        GalerkinSolution {
            added_mass: AddedMass::from_matrix(m),
            doublet,
            normal_velocity,
            unknowns: nd,
            triangles: tris.len(),
            rim,
            faceting,
            faceting_flat_energy: std::array::from_fn(|j| flat[j][j]),
            measures: MeshMeasures {
                crease_edges: creases,
                ..mesh_measures(tris, mesh)
            },
            free_edges: self.free_edges,
            assembly_time_s,
            solve_time_s,
            faceting_time_s,
            memory_bytes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collapsed_rules_integrate_polynomials() {
        for smooth in [false, true] {
            let r = collapsed_rule(6, smooth);
            let s: f64 = r.iter().map(|(_, w)| w).sum();
            assert!((s - 1.0).abs() < 1e-12);
            // int over the reference triangle of l1^2 / area = 2 * 2! / 4! = 1/6
            let s2: f64 = r.iter().map(|(l, w)| w * l[1] * l[1]).sum();
            assert!((s2 - 1.0 / 6.0).abs() < 1e-6, "{s2}");
        }
    }

    /// `int lambda / (sqrt(d) r)` over a triangle with an edge on the free edge against a brute
    /// force rule with many points.
    #[test]
    fn inner_scalars_agree_with_brute_force() {
        let v = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.3, 0.8, 0.0),
        ];
        let c = (v[1] - v[0]).cross(v[2] - v[0]);
        let n = c.normalize();
        let a2 = c.length();
        let grad: [DVec3; 3] =
            std::array::from_fn(|i| n.cross(v[(i + 2) % 3] - v[(i + 1) % 3]) / a2);
        let d = [0.0, 0.0, 0.8];
        let t = Tri {
            v,
            dof: [0, 1, 2],
            d,
            n,
            area: 0.5 * a2,
            centroid: (v[0] + v[1] + v[2]) / 3.0,
            diam: 1.0,
            grad,
            grad_d: grad[2] * 0.8,
            panel: 0,
            vid: [0, 1, 2],
        };
        let x = DVec3::new(0.4, 0.3, 0.05);
        let g = |n| (Gauss::new(n, false), Gauss::new(n, true));
        let brute = t.inner_scalars(x, &g(60), Basis::EdgeWeighted);
        let quick = t.inner_scalars(x, &g(8), Basis::EdgeWeighted);
        for k in 0..3 {
            assert!(
                ((quick[k] - brute[k]) / brute[k]).abs() < 2e-3,
                "{k}: {} vs {}",
                quick[k],
                brute[k]
            );
        }
    }
}
