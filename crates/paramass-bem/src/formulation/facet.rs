//! The faceting of a closed mesh, measured: the sagittas of the smooth surface through the
//! vertices above the panel edges, the volume between the panels and that surface, how far
//! the surface turns along an edge, and the share of the flow's energy at sharp convex edges.
//! The defect correction ([`super::defect`]) lifts the panels onto that surface; the error
//! estimate ([`super::error_estimate`]) uses the measures.
//!
//! # Method
//! * The smooth surface's normal at a vertex: the quadric fit of [`crate::mesh::normals`]; an
//!   edge's sagitta `s_e` (the height of the surface above its midpoint) from its two vertex
//!   normals, [`crate::mesh::normals::edge_sagitta`].
//! * The gap over a panel: zero at the vertices and `s_e` at the edge midpoints, interpolated by
//!   the 6-node triangle or the 8-node quadrilateral; its integral is `(A / 3) sum_e s_e` for
//!   both (the mid-edge shape functions integrate to `A / 3`, the corner ones to 0 and `-A / 12`
//!   at zero corner values; Zienkiewicz & Taylor, *The Finite Element Method* vol. 1, sec. 8.8).
//! * Creases (panels meeting at more than [`CREASE_DEG`]) are sharp edges of the body: at a
//!   vertex on one, each panel takes the normal of the panels on its own side, so a flat face
//!   stays flat (zero sagittas).
//! * The slip speed `|grad_S phi - v^t|` at a centroid (for the crease share): the
//!   least-squares gradient in the panel's plane from the potentials of the panels sharing an
//!   edge with it.

use crate::mesh::normals::{crease_vertices, edge_sagitta, quadric_vertex_normals, CREASE_DEG};
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// The faceting measures of a closed mesh (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacetingMeasures {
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

/// One panel's share: its gap volume (signed and unsigned), largest edge turning angle and the
/// six modes' squared slip speeds `|grad_S phi - v^t|^2`.
type PanelTerms = ((f64, f64), f64, [f64; 6]);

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

/// The sagitta of each panel edge (`edge e` from node `e` to node `e + 1`), m: the height of
/// the smooth surface through the vertices above the edge's midpoint
/// ([`crate::mesh::normals::edge_sagitta`] from the quadric vertex normals; near a crease
/// each panel takes the area-weighted normal of the panels on its own side, so a flat face
/// has zero sagittas). Entries past the panel's node count are 0.
pub fn panel_sagittas(mesh: &Mesh) -> Vec<[f64; 4]> {
    let normal_at = normal_rule(mesh);
    (0..mesh.len())
        .into_par_iter()
        .map(|k| {
            let nodes = mesh.panels[k].node_slice();
            let mut s = [0.0; 4];
            for e in 0..nodes.len() {
                let (a, b) = (nodes[e], nodes[(e + 1) % nodes.len()]);
                s[e] = edge_sagitta(
                    mesh.vertices[a],
                    mesh.vertices[b],
                    normal_at(a, k),
                    normal_at(b, k),
                );
            }
            s
        })
        .collect()
}

/// The volume between a panel of area `area` and the smooth surface above it, from its edges'
/// sagittas (module docs): `(A / 3) sum_e s_e`, m^3, positive where the surface lies outside.
pub(crate) fn gap_volume(area: f64, sagittas: &[f64]) -> f64 {
    area / 3.0 * sagittas.iter().sum::<f64>()
}

/// The smooth surface's normal at vertex `v` as seen from panel `k` (see [`panel_sagittas`]).
fn normal_rule(mesh: &Mesh) -> impl Fn(usize, usize) -> DVec3 + Sync + '_ {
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
    move |v: usize, k: usize| -> DVec3 {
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
    }
}

/// The faceting measures (module docs) of a closed mesh with the potentials `potential` (per
/// panel, six modes, per unit velocity; rotations about `x_ref`) and its [`panel_sagittas`].
pub fn faceting_measures(
    mesh: &Mesh,
    potential: &[[f64; 6]],
    x_ref: DVec3,
    sagittas: &[[f64; 4]],
) -> FacetingMeasures {
    let cos_crease = CREASE_DEG.to_radians().cos();
    let uses = mesh.edge_uses();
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
            let (mut sag_abs, mut turn) = (0.0, 0.0f64);
            for e in 0..nodes.len() {
                let (a, b) = (nodes[e], nodes[(e + 1) % nodes.len()]);
                let (xa, xb) = (mesh.vertices[a], mesh.vertices[b]);
                let s = sagittas[k][e];
                sag_abs += s.abs();
                let l = xa.distance(xb);
                if l > 0.0 {
                    turn = turn.max((8.0 * s / l).abs());
                }
            }
            let gap = gap_volume(p.area, &sagittas[k][..nodes.len()]);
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
            let slip: [f64; 6] = std::array::from_fn(|m| w[m].length_squared());
            ((gap, p.area / 3.0 * sag_abs), turn, slip)
        })
        .collect();
    let (mut gap_volume, mut unsigned_gap_volume) = (0.0, 0.0);
    let mut max_turn = (0.0f64, 0usize);
    let mut slip_energy = [0.0f64; 6];
    for (k, (g, turn, sl)) in per_panel.iter().enumerate() {
        for (e, s) in slip_energy.iter_mut().zip(sl) {
            *e += mesh.panels[k].area * s;
        }
        gap_volume += g.0;
        unsigned_gap_volume += g.1;
        if *turn > max_turn.0 {
            max_turn = (*turn, k);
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
                *e += strength * (pa.area * per_panel[a].2[m] + pb.area * per_panel[b].2[m]);
            }
        }
    }
    FacetingMeasures {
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
