//! Recovering the quadrilaterals a triangulated structured mesh was made from.
//!
//! Mesh files in STL hold triangles only, so a structured quadrilateral mesh (a gored canopy
//! from `paramass canopy --stl`, or any quad mesh exported through STL) arrives with each
//! quadrilateral split along a diagonal. Constant-doublet panels are biased low on triangles
//! (OPEN_SHELL.md: -0.3 % on the 20-gore canopy against the same canopy as quadrilaterals, and
//! -0.8 % to -2.9 % on triangulated sheets), so the circulant path, which uses them, first
//! undoes the split where it can.
//!
//! # Rule
//! Every edge shared by two triangles of the same orientation is a candidate when the angle
//! between their normals is at most [`MAX_FOLD_DEG`] and the quadrilateral they form is strictly
//! convex in their mean plane; its quality is the largest departure of a corner angle from 90
//! degrees. Candidates are merged greedily, best quality first (ties by vertex index), each
//! triangle at most once, and only up to [`MAX_SKEW_DEG`]: across the diagonal of a split
//! quadrilateral the corners are those of the quadrilateral, across one of its sides they
//! include the triangles' acute angles (a 45/135-degree parallelogram on a split square grid),
//! so the split is undone on reasonable quadrilateral meshes. Triangles that do not pair stay
//! triangles; the orientation is kept. The pairing is geometric, so a mesh with a cyclic
//! symmetry keeps it unless a tie breaks it; the caller checks the symmetry again on the
//! result.

use super::{Mesh, MeshError};
use glam::DVec3;

/// Largest angle between the normals of two triangles merged into one quadrilateral, degrees.
pub const MAX_FOLD_DEG: f64 = 15.0;

/// Largest departure of a corner angle from 90 degrees in a merged quadrilateral, degrees.
pub const MAX_SKEW_DEG: f64 = 60.0;

/// The result of [`recombine_triangles`].
#[derive(Debug, Clone)]
pub struct Recombined {
    /// The mesh with merged pairs as quadrilaterals (same vertices).
    pub mesh: Mesh,
    /// For each panel of `mesh`, the panels of the input it covers (one or two).
    pub sources: Vec<Vec<usize>>,
    /// Number of quadrilaterals made.
    pub merged: usize,
}

/// Merges pairs of triangles of `mesh` back into quadrilaterals by the rule of the module
/// docs. Returns `None` when no pair merges (or the mesh has quadrilaterals already).
pub fn recombine_triangles(mesh: &Mesh) -> Option<Recombined> {
    if mesh.panels.iter().any(|p| p.n_nodes != 3) {
        return None;
    }
    let v = &mesh.vertices;
    let by_edge = mesh.edge_uses();
    let cos_fold = MAX_FOLD_DEG.to_radians().cos();
    // Candidates: (quality in degrees, edge, first triangle, second, corners).
    type Candidate = (f64, (usize, usize), usize, usize, [usize; 4]);
    let mut cand: Vec<Candidate> = Vec::new();
    for (&e, uses) in &by_edge {
        let [(i, k), (j, _)] = uses[..] else { continue };
        let (p, q) = (&mesh.panels[i], &mesh.panels[j]);
        let (a, b, c) = (p.nodes[k], p.nodes[(k + 1) % 3], p.nodes[(k + 2) % 3]);
        // Same orientation: the second triangle runs the shared edge as b -> a.
        let kq = (0..3).find(|&m| q.nodes[m] == b);
        let Some(kq) = kq.filter(|&m| q.nodes[(m + 1) % 3] == a) else {
            continue;
        };
        let d = q.nodes[(kq + 2) % 3];
        if p.normal.dot(q.normal) < cos_fold {
            continue;
        }
        // a -> d -> b -> c keeps the first triangle's orientation (a, b, c).
        let corners = [a, d, b, c];
        let pts = corners.map(|n| v[n]);
        if !strictly_convex(pts, (p.normal + q.normal).normalize_or_zero()) {
            continue;
        }
        let skew = (0..4).fold(0.0f64, |m, t| {
            let (u, w) = (pts[(t + 3) % 4] - pts[t], pts[(t + 1) % 4] - pts[t]);
            m.max((u.angle_between(w).to_degrees() - 90.0).abs())
        });
        if skew <= MAX_SKEW_DEG {
            cand.push((skew, e, i, j, corners));
        }
    }
    cand.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut quad_of: Vec<Option<[usize; 4]>> = vec![None; mesh.len()];
    let mut partner = vec![usize::MAX; mesh.len()];
    let mut merged = 0;
    for &(_, _, i, j, corners) in &cand {
        if partner[i] == usize::MAX && partner[j] == usize::MAX {
            partner[i] = j;
            partner[j] = i;
            quad_of[i.min(j)] = Some(corners);
            merged += 1;
        }
    }
    if merged == 0 {
        return None;
    }
    let mut faces: Vec<Vec<usize>> = Vec::with_capacity(mesh.len() - merged);
    let mut sources: Vec<Vec<usize>> = Vec::with_capacity(mesh.len() - merged);
    for (i, p) in mesh.panels.iter().enumerate() {
        match (partner[i], quad_of[i]) {
            (usize::MAX, _) => {
                faces.push(p.nodes[..3].to_vec());
                sources.push(vec![i]);
            }
            (j, Some(corners)) => {
                faces.push(corners.to_vec());
                sources.push(vec![i, j]);
            }
            // The second triangle of a pair: its quadrilateral was written with the first.
            _ => {}
        }
    }
    let mesh: Result<Mesh, MeshError> = Mesh::new(v.clone(), &faces);
    Some(Recombined {
        mesh: mesh.ok()?,
        sources,
        merged,
    })
}

/// True when the quadrilateral `q` (in order) turns the same way at every corner about `n`.
fn strictly_convex(q: [DVec3; 4], n: DVec3) -> bool {
    (0..4).all(|k| {
        let (a, b, c) = (q[k], q[(k + 1) % 4], q[(k + 2) % 4]);
        (b - a).cross(c - b).dot(n) > 0.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_triangles(n: usize, diagonal_flip: bool) -> Mesh {
        let mut v = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                v.push(DVec3::new(i as f64, j as f64 * 1.3, 0.02 * (i * j) as f64));
            }
        }
        let id = |i: usize, j: usize| j * (n + 1) + i;
        let mut f = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if diagonal_flip {
                    f.push(vec![a, b, d]);
                    f.push(vec![b, c, d]);
                } else {
                    f.push(vec![a, b, c]);
                    f.push(vec![a, c, d]);
                }
            }
        }
        Mesh::new(v, &f).unwrap()
    }

    #[test]
    fn a_split_grid_becomes_its_quadrilaterals_again() {
        for flip in [false, true] {
            let t = grid_triangles(6, flip);
            let r = recombine_triangles(&t).unwrap();
            assert_eq!(r.merged, 36);
            assert_eq!(r.mesh.len(), 36);
            assert!(r.mesh.panels.iter().all(|p| p.n_nodes == 4));
            // The quads are slightly warped (z = 0.02 i j): their projected area is a little
            // smaller than that of the two triangles.
            assert!((r.mesh.area() - t.area()).abs() < 1e-3 * t.area());
            assert!(r.mesh.check().is_consistently_oriented());
            let covered: usize = r.sources.iter().map(Vec::len).sum();
            assert_eq!(covered, t.len());
            // Same normals as the triangles they came from, and each quad is a cell of the
            // grid (its centroid at a cell centre), not a pair across a cell's side.
            for (p, s) in r.mesh.panels.iter().zip(&r.sources) {
                assert!(p.normal.dot(t.panels[s[0]].normal) > 0.99);
                let (x, y) = (p.centroid.x - 0.5, p.centroid.y / 1.3 - 0.5);
                assert!(
                    (x - x.round()).abs() < 0.02 && (y - y.round()).abs() < 0.02,
                    "{p:?}"
                );
            }
        }
    }

    #[test]
    fn folds_and_quads_are_left_alone() {
        // A sharp fold along the shared diagonal (90 degrees) is not merged.
        let v = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 0.0) + DVec3::new(2.0, 1.0, 0.0) * 0.5 + DVec3::Z * 1.2,
        ];
        let m = Mesh::new(v, &[vec![0, 1, 2], vec![0, 2, 3]]).unwrap();
        assert!(recombine_triangles(&m).is_none());
        // A quadrilateral mesh is returned as it is (None).
        let q = Mesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::X + DVec3::Y, DVec3::Y],
            &[vec![0, 1, 2, 3]],
        )
        .unwrap();
        assert!(recombine_triangles(&q).is_none());
    }
}
