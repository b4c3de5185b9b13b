//! Normals and edge sagittas of the smooth surface through a mesh's vertices, the geometry of
//! the sheets' faceting correction ([`crate::galerkin`]) and of the closed bodies' lifted
//! panels ([`crate::formulation::defect`], [`crate::formulation::facet`]).
//!
//! # Vertex normals
//! A least-squares quadric `z = a x^2 + b x y + c y^2 + d x + e y` through the vertex and its two
//! rings of neighbours, in the frame of the area-weighted facet normal; the normal is that of the
//! quadric at the vertex. Exact for quadric surfaces; for a sphere of radius `R` the slope error
//! is `O(h^3 / R^3)`. With fewer than six neighbours in the two rings (or a singular fit) the
//! area-weighted facet normal is kept.
//!
//! # Edge sagitta
//! The quadratic curve through the edge's ends `a`, `b` whose tangents are normal to `n_a` and
//! `n_b` has its midpoint at `(x_a + x_b)/2 + s n_ab`, `s = (x_b - x_a) . (n_b - n_a) / 8`,
//! `n_ab` the mean normal [derived: for a circle of radius `R`, `n_b - n_a = (x_b - x_a) / R` and
//! `s` is the sagitta `l^2 / (8 R)`]. `s > 0` when the surface bulges along the normals.

use glam::DVec3;
use rayon::prelude::*;

/// Two panels meeting at more than this angle (degrees) between their normals meet at a crease
/// (a sharp edge of the body, not faceting of a smooth surface): the corrections neither round
/// it off nor reconstruct across it.
pub const CREASE_DEG: f64 = 30.0;

/// The vertices on a crease: an edge whose two panels' normals differ by more than
/// [`CREASE_DEG`] marks both its ends.
pub fn crease_vertices(mesh: &crate::mesh::Mesh) -> Vec<bool> {
    let cos_crease = CREASE_DEG.to_radians().cos();
    let mut on = vec![false; mesh.vertices.len()];
    for (&(a, b), u) in &mesh.edge_uses() {
        if u.len() == 2 && mesh.panels[u[0].0].normal.dot(mesh.panels[u[1].0].normal) < cos_crease {
            on[a] = true;
            on[b] = true;
        }
    }
    on
}

/// Vertex normals of the smooth surface through the mesh (module docs). `faces` lists each
/// face's vertex indices, unit normal and area; `vertices` are the positions. Vertices used by no
/// face get a zero normal.
pub fn quadric_vertex_normals<'a>(
    vertices: &[DVec3],
    faces: impl IntoIterator<Item = (&'a [usize], DVec3, f64)>,
) -> Vec<DVec3> {
    let nv = vertices.len();
    let mut n0 = vec![DVec3::ZERO; nv];
    let mut nbr: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for (nodes, normal, area) in faces {
        let k = nodes.len();
        for i in 0..k {
            let (a, b) = (nodes[i], nodes[(i + 1) % k]);
            n0[a] += normal * area;
            if !nbr[a].contains(&b) {
                nbr[a].push(b);
            }
            if !nbr[b].contains(&a) {
                nbr[b].push(a);
            }
        }
    }
    (0..nv)
        .into_par_iter()
        .map(|v| {
            let n = n0[v].normalize_or_zero();
            if n == DVec3::ZERO {
                return n;
            }
            let mut ring: Vec<usize> = nbr[v].clone();
            for &a in &nbr[v] {
                for &b in &nbr[a] {
                    if b != v && !ring.contains(&b) {
                        ring.push(b);
                    }
                }
            }
            if ring.len() < 6 {
                return n;
            }
            let e1 = n.any_orthonormal_vector();
            let e2 = n.cross(e1);
            // Normal equations of the 5-parameter quadric fit.
            let mut m = [[0.0f64; 6]; 5];
            for &q in &ring {
                let r = vertices[q] - vertices[v];
                let (x, y, z) = (r.dot(e1), r.dot(e2), r.dot(n));
                let phi = [x * x, x * y, y * y, x, y];
                for i in 0..5 {
                    for j in 0..5 {
                        m[i][j] += phi[i] * phi[j];
                    }
                    m[i][5] += phi[i] * z;
                }
            }
            match solve5(m) {
                Some(c) => (n - e1 * c[3] - e2 * c[4]).normalize_or_zero(),
                None => n,
            }
        })
        .collect()
}

/// The sagitta `s = (x_b - x_a) . (n_b - n_a) / 8` of the edge from `x_a` to `x_b` with vertex
/// normals `n_a`, `n_b` (module docs).
#[inline]
pub fn edge_sagitta(xa: DVec3, xb: DVec3, na: DVec3, nb: DVec3) -> f64 {
    (xb - xa).dot(nb - na) / 8.0
}

/// Gaussian elimination with partial pivoting on a 5x6 augmented matrix.
pub(crate) fn solve5(mut m: [[f64; 6]; 5]) -> Option<[f64; 5]> {
    let scale = (0..5).fold(0.0f64, |a, i| a.max(m[i][i].abs()));
    for c in 0..5 {
        let p = (c..5).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[p][c].is_nan() || m[p][c].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(c, p);
        let pivot = m[c];
        for row in m.iter_mut().skip(c + 1) {
            let f = row[c] / pivot[c];
            for (x, p) in row.iter_mut().zip(pivot.iter()).skip(c) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; 5];
    for c in (0..5).rev() {
        let mut s = m[c][5];
        for k in c + 1..5 {
            s -= m[c][k] * x[k];
        }
        x[c] = s / m[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn worst_normal_error(r: f64, freq: usize) -> (f64, crate::mesh::Mesh, Vec<DVec3>) {
        let m = crate::mesh::generate::icosphere(r, freq).unwrap();
        let faces = m.panels.iter().map(|p| (p.node_slice(), p.normal, p.area));
        let n = quadric_vertex_normals(&m.vertices, faces);
        let worst = m
            .vertices
            .iter()
            .zip(&n)
            .map(|(x, n)| (x.normalize() - *n).length())
            .fold(0.0f64, f64::max);
        (worst, m, n)
    }

    #[test]
    fn sphere_normals_are_radial_and_sagitta_is_the_circles() {
        // Independent oracles: on a sphere the normal is x / R (error O(h^3): halving h divides
        // it by about 8) and an edge's sagitta is R - sqrt(R^2 - l^2 / 4).
        let r = 2.0;
        let (e6, m, n) = worst_normal_error(r, 6);
        let (e12, _, _) = worst_normal_error(r, 12);
        assert!(e6 < 1e-3, "normal error {e6}");
        assert!(
            e6 / e12 > 6.0,
            "normal error {e6} -> {e12}: not third order"
        );
        let p = &m.panels[0];
        let (a, b) = (p.nodes[0], p.nodes[1]);
        let l = m.vertices[a].distance(m.vertices[b]);
        let s = edge_sagitta(m.vertices[a], m.vertices[b], n[a], n[b]);
        let exact = r - (r * r - l * l / 4.0).sqrt();
        assert!((s / exact - 1.0).abs() < 1e-2, "sagitta {s} vs {exact}");
    }
}
