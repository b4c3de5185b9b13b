//! The faceting error of a closed body, computed: the first-order change of the added-mass
//! matrix when the flat panels are replaced by the smooth surface through their vertices.
//!
//! # Method
//! For a body whose surface moves by `V_n` along the normal (out of the body into the fluid),
//! the added mass changes by (Hadamard shape derivative of the kinetic energy)
//!
//! `d lambda_ij = rho integral_S [ (grad phi_i - v_i) . (grad phi_j - v_j) - v_i . v_j ] V_n dS`
//!
//! with `v_i` the rigid velocity field of mode `i` (`e_i` for translations, `e_(i-3) x (x - x_ref)`
//! for rotations) and `phi_i` its potential. [Derived, docs/physics.md section 3, "Corrections of the direct method": `phi_i`
//! minimises `F(psi) = integral_fluid |grad psi|^2 + 2 integral_S psi v_i . n dS`, whose minimum
//! is `-lambda_ii / rho`; at fixed `psi` the first term loses `integral_S |grad psi|^2 V_n` and
//! the second, written `2 integral_body div(psi v_i) dV` (`div v_i = 0`), gains
//! `2 integral_S grad psi . v_i V_n`; the envelope theorem gives the formula, polarised for
//! `i != j`. Check: a sphere of radius `a` in translation gives `d lambda / da = 2 pi rho a^2`,
//! the derivative of `(2/3) pi rho a^3`.] Since `(grad phi - v) . n = 0` on the surface, only
//! the surface gradient `grad_S phi` and the tangential part of `v` enter the first product.
//!
//! # Discretisation
//! * `V_n` over a panel: zero at the vertices, the edge sagittas `s_e` of
//!   [`crate::mesh::normals`] at the edge midpoints; its integral is `(A / 3) sum_e s_e` for the
//!   6-node triangle and for the 8-node quadrilateral alike (the mid-edge shape functions
//!   integrate to `A / 3`, the corner ones to 0 and `-A / 12` at zero corner values; Zienkiewicz
//!   & Taylor, *The Finite Element Method* vol. 1, sec. 8.8).
//! * `grad_S phi` at a centroid: the least-squares gradient in the panel's plane from the
//!   potentials of the panels sharing an edge with it (first order, second on symmetric
//!   stencils).
//! * The integrand is taken at the centroid (one point per panel).
//! * Creases (panels meeting at more than [`CREASE_DEG`]) are sharp edges of the body: at a
//!   vertex on one, each panel takes the normal of the panels on its own side, so a flat face
//!   stays flat, and gradients are not taken across it.
//!
//! The change is of order `h^2` (the sagittas); the error of this estimate of the faceting error
//! is of higher order in `h`. On a flat-faced body (a box) it is zero.

use crate::mesh::normals::{crease_vertices, edge_sagitta, quadric_vertex_normals, CREASE_DEG};
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// The faceting change of the closed-body matrix and the volume between the panels and the
/// smooth surface through the vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacetingChange {
    /// `d lambda_ij` to add to the flat-panel matrix (symmetric), in the matrix's units.
    pub delta: [[f64; 6]; 6],
    /// `integral V_n dS`, m^3 (positive when the smooth surface lies outside the panels).
    pub gap_volume: f64,
    /// The same with each edge's sagitta taken by its size, `sum_k (A_k / 3) sum_e |s_e|`, m^3:
    /// the volume between the panels and the smooth surface whichever side it lies on (equal
    /// to `gap_volume` on a convex body; concave and saddle parts do not cancel convex ones).
    pub unsigned_gap_volume: f64,
    /// The largest angle (rad) through which the smooth surface turns along one panel edge,
    /// `8 s / l` for an edge of length `l` and sagitta `s`, and the panel it belongs to: the
    /// first-order change assumes this is small.
    pub max_turn: (f64, usize),
    /// Per mode, the share of the slip-flow energy `sum_k A_k |grad_S phi - v^t|^2` carried by
    /// the panels along convex creases, each weighted by the strength of the flow's
    /// singularity there, `3 (1 - pi / alpha)` (1 for a right-angled edge; `alpha = pi +
    /// theta` the fluid-side angle, `theta` the angle between the normals; the velocity grows
    /// like `r^(pi / alpha - 1)` at the edge: Batchelor, *An Introduction to Fluid Dynamics*,
    /// sec. 6.5). The panels' own error there falls slowly with refinement (order about 1.2
    /// on a box).
    pub crease_fraction: [f64; 6],
    /// Number of convex crease edges.
    pub crease_edges: usize,
}

/// One panel's share: its matrix change, gap volume (signed and unsigned), largest edge turning
/// angle and the six modes' squared slip speeds `|grad_S phi - v^t|^2`.
type PanelTerms = ([[f64; 6]; 6], (f64, f64), f64, [f64; 6]);

/// The rigid velocity field of mode `m` at `x` about `x_ref`.
#[inline]
pub(crate) fn mode_velocity(m: usize, x: DVec3, x_ref: DVec3) -> DVec3 {
    let mut e = DVec3::ZERO;
    e[m % 3] = 1.0;
    if m < 3 {
        e
    } else {
        e.cross(x - x_ref)
    }
}

/// The faceting change (module docs) for the potentials `potential` (per panel, six modes,
/// per unit velocity) of a closed mesh, density `rho`, reference point `x_ref`.
pub fn faceting_change(
    mesh: &Mesh,
    potential: &[[f64; 6]],
    rho: f64,
    x_ref: DVec3,
) -> FacetingChange {
    let vn = quadric_vertex_normals(
        &mesh.vertices,
        mesh.panels
            .iter()
            .map(|p| (p.node_slice(), p.normal, p.area)),
    );
    let cos_crease = CREASE_DEG.to_radians().cos();
    // Near a crease each panel uses the area-weighted normal of the panels around the vertex on
    // its own side of the crease (within CREASE_DEG of its normal).
    let by_vertex = mesh.vertex_panels();
    let mut near_crease = crease_vertices(mesh);
    let uses = mesh.edge_uses();
    // The vertex normals' quadric fit reaches two rings: within two rings of a crease it is
    // replaced by the side's area-weighted normal.
    for _ in 0..2 {
        let mut grown = near_crease.clone();
        for p in &mesh.panels {
            let n = p.node_slice();
            if n.iter().any(|&v| near_crease[v]) {
                for &v in n {
                    grown[v] = true;
                }
            }
        }
        near_crease = grown;
    }
    let normal_at = |v: usize, k: usize| -> DVec3 {
        if !near_crease[v] {
            return vn[v];
        }
        let nk = mesh.panels[k].normal;
        by_vertex[v]
            .iter()
            .map(|&b| &mesh.panels[b])
            .filter(|p| p.normal.dot(nk) >= cos_crease)
            .map(|p| p.normal * p.area)
            .sum::<DVec3>()
            .normalize_or_zero()
    };
    let mut nbrs: Vec<Vec<usize>> = vec![Vec::new(); mesh.len()];
    for u in uses.values() {
        for &(a, _) in u {
            for &(b, _) in u {
                let smooth = mesh.panels[a].normal.dot(mesh.panels[b].normal) >= cos_crease;
                if a != b && smooth && !nbrs[a].contains(&b) {
                    nbrs[a].push(b);
                }
            }
        }
    }
    // The same sums in the same order on every run (the edge map's order is random).
    for nb in &mut nbrs {
        nb.sort_unstable();
    }
    let per_panel: Vec<PanelTerms> = (0..mesh.len())
        .into_par_iter()
        .map(|k| {
            let p = &mesh.panels[k];
            let nodes = p.node_slice();
            let (mut sag, mut sag_abs, mut turn) = (0.0, 0.0, 0.0f64);
            for e in 0..nodes.len() {
                let (a, b) = (nodes[e], nodes[(e + 1) % nodes.len()]);
                let (xa, xb) = (mesh.vertices[a], mesh.vertices[b]);
                let s = edge_sagitta(xa, xb, normal_at(a, k), normal_at(b, k));
                sag += s;
                sag_abs += s.abs();
                let l = xa.distance(xb);
                if l > 0.0 {
                    turn = turn.max((8.0 * s / l).abs());
                }
            }
            let gap = p.area / 3.0 * sag;
            let n = p.normal;
            let e1 = n.any_orthonormal_vector();
            let e2 = n.cross(e1);
            // Least-squares surface gradient: sum d d^T g = sum d (phi_b - phi_k).
            let (mut m11, mut m12, mut m22) = (0.0, 0.0, 0.0);
            let mut r = [[0.0f64; 2]; 6];
            for &b in &nbrs[k] {
                let d = mesh.panels[b].centroid - p.centroid;
                let (d1, d2) = (d.dot(e1), d.dot(e2));
                m11 += d1 * d1;
                m12 += d1 * d2;
                m22 += d2 * d2;
                for (m, rm) in r.iter_mut().enumerate() {
                    let dphi = potential[b][m] - potential[k][m];
                    rm[0] += d1 * dphi;
                    rm[1] += d2 * dphi;
                }
            }
            let det = m11 * m22 - m12 * m12;
            let grad: [DVec3; 6] = std::array::from_fn(|m| {
                if det > 1e-12 * (m11 + m22).powi(2) {
                    let g1 = (m22 * r[m][0] - m12 * r[m][1]) / det;
                    let g2 = (m11 * r[m][1] - m12 * r[m][0]) / det;
                    e1 * g1 + e2 * g2
                } else {
                    DVec3::ZERO
                }
            });
            let v: [DVec3; 6] = std::array::from_fn(|m| mode_velocity(m, p.centroid, x_ref));
            let w: [DVec3; 6] = std::array::from_fn(|m| grad[m] - (v[m] - v[m].dot(n) * n));
            let mut d = [[0.0; 6]; 6];
            for i in 0..6 {
                for j in 0..6 {
                    d[i][j] = rho * gap * (w[i].dot(w[j]) - v[i].dot(v[j]));
                }
            }
            let slip: [f64; 6] = std::array::from_fn(|m| w[m].length_squared());
            (d, (gap, p.area / 3.0 * sag_abs), turn, slip)
        })
        .collect();
    let mut delta = [[0.0; 6]; 6];
    let (mut gap_volume, mut unsigned_gap_volume) = (0.0, 0.0);
    let mut max_turn = (0.0f64, 0usize);
    let mut slip_energy = [0.0f64; 6];
    for (k, (d, g, turn, sl)) in per_panel.iter().enumerate() {
        for (e, s) in slip_energy.iter_mut().zip(sl) {
            *e += mesh.panels[k].area * s;
        }
        gap_volume += g.0;
        unsigned_gap_volume += g.1;
        if *turn > max_turn.0 {
            max_turn = (*turn, k);
        }
        for i in 0..6 {
            for j in 0..6 {
                delta[i][j] += d[i][j];
            }
        }
    }
    let mut crease_energy = [0.0f64; 6];
    let mut crease_edges = 0;
    for u in uses.values() {
        if let [(a, _), (b, _)] = u[..] {
            let (pa, pb) = (&mesh.panels[a], &mesh.panels[b]);
            let c = pa.normal.dot(pb.normal).clamp(-1.0, 1.0);
            // Convex: each panel's centroid lies behind the other's plane.
            if c >= cos_crease || (pb.centroid - pa.centroid).dot(pa.normal) >= 0.0 {
                continue;
            }
            crease_edges += 1;
            let alpha = std::f64::consts::PI + c.acos();
            let strength = 3.0 * (1.0 - std::f64::consts::PI / alpha);
            for (m, e) in crease_energy.iter_mut().enumerate() {
                *e += strength * (pa.area * per_panel[a].3[m] + pb.area * per_panel[b].3[m]);
            }
        }
    }
    FacetingChange {
        delta,
        gap_volume,
        unsigned_gap_volume,
        max_turn,
        crease_edges,
        crease_fraction: std::array::from_fn(|m| {
            if slip_energy[m] > 0.0 {
                crease_energy[m] / slip_energy[m]
            } else {
                0.0
            }
        }),
    }
}
