//! What is wrong with a mesh, by name: holes in a body that looks closed, gaps left by
//! duplicated vertices that were not merged, non-manifold edges, bodies nested in or
//! intersecting each other, and coordinates whose size or offset leaves too few digits.
//!
//! Used by [`crate::problem::solve`] before anything is assembled, so that a defect is reported
//! as what it is instead of surfacing as a wrong number or a "degenerate panel".
//!
//! Tests (geometric, with the thresholds below): a body is *near-closed* when its free edges
//! are short compared with its size, `L_free < NEAR_CLOSED * sqrt(A)` (`L_free` the total
//! free-edge length, `A` the area). For a canopy or disk `L_free / sqrt(A)` is about 2 to 4
//! (the skirt's perimeter); a sphere with one panel missing out of 2000 has about 0.07.
//! Nesting and intersection use the winding number of a component's vertices with respect to
//! another closed component, `w(x) = sum_panels Omega(x) / (4 pi)` (1 inside, 0 outside, for
//! outward normals; van Oosterom & Strackee 1983 for the solid angles).

use std::collections::HashMap;

use glam::DVec3;

use super::{Mesh, MeshError};
use crate::kernel::triangle_solid_angle;

/// Free-edge length over the square root of the area below which an open mesh is taken for a
/// closed body with a hole.
pub const NEAR_CLOSED: f64 = 0.5;

/// The largest bounding-box diagonal accepted, m (coordinates are in metres).
pub const MAX_SIZE_M: f64 = 1e6;
/// The smallest bounding-box diagonal accepted, m.
pub const MIN_SIZE_M: f64 = 1e-6;
/// The largest distance of the mesh's centre from the origin, in bounding-box diagonals.
/// Beyond it double precision keeps fewer than about 10 significant digits of the panel
/// geometry (`2.2e-16 * 1e6`).
pub const MAX_OFFSET_RATIO: f64 = 1e6;

/// Two free edges that lie on top of each other: a seam whose vertices were duplicated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// One free edge (vertex pair).
    pub first: (usize, usize),
    /// The free edge it nearly coincides with.
    pub second: (usize, usize),
    /// Largest distance between corresponding end points, m.
    pub distance: f64,
}

/// The topology of a mesh: free edges and their loops, non-manifold edges, gaps, components.
#[derive(Debug, Clone)]
pub struct Topology {
    /// Edges used by one panel, sorted vertex pairs.
    pub free_edges: Vec<(usize, usize)>,
    /// The free edges chained into loops (vertex lists).
    pub loops: Vec<Vec<usize>>,
    /// Total free-edge length, m.
    pub free_length: f64,
    /// Total area, m^2.
    pub area: f64,
    /// Edges used by more than two panels, with those panels.
    pub nonmanifold: Vec<((usize, usize), Vec<usize>)>,
    /// Free-edge pairs that nearly coincide.
    pub gaps: Vec<Gap>,
    /// Component (edge-connected) of each panel.
    pub component: Vec<usize>,
    /// Number of components.
    pub components: usize,
    /// Whether each component is closed (no free edge).
    pub closed_component: Vec<bool>,
}

impl Topology {
    /// `L_free / sqrt(A)`, the near-closed indicator (0 for a closed mesh).
    pub fn free_edge_ratio(&self) -> f64 {
        if self.area > 0.0 {
            self.free_length / self.area.sqrt()
        } else {
            0.0
        }
    }

    /// True when the mesh has free edges but few (see [`NEAR_CLOSED`]).
    pub fn is_near_closed(&self) -> bool {
        !self.free_edges.is_empty() && self.free_edge_ratio() < NEAR_CLOSED
    }

    /// The error naming a near-closed mesh's hole.
    pub fn hole_error(&self) -> MeshError {
        let example = self
            .loops
            .iter()
            .min_by_key(|l| l.len())
            .cloned()
            .unwrap_or_default();
        MeshError::Hole {
            free_edges: self.free_edges.len(),
            loops: self.loops.len(),
            ratio: self.free_edge_ratio(),
            example: example.into_iter().take(12).collect(),
        }
    }
}

/// Analyses the edges of `mesh`.
pub fn topology(mesh: &Mesh) -> Topology {
    let edges: HashMap<(usize, usize), Vec<usize>> = mesh
        .edge_uses()
        .into_iter()
        .map(|(e, uses)| (e, uses.into_iter().map(|(pi, _)| pi).collect()))
        .collect();
    let mut free_edges = Vec::new();
    let mut nonmanifold = Vec::new();
    // Union-find over panels sharing an edge.
    let mut parent: Vec<usize> = (0..mesh.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut keys: Vec<_> = edges.keys().copied().collect();
    keys.sort_unstable();
    for key in &keys {
        let users = &edges[key];
        match users.len() {
            1 => free_edges.push(*key),
            2 => {}
            _ => nonmanifold.push((*key, users.clone())),
        }
        for w in users.windows(2) {
            let (a, b) = (find(&mut parent, w[0]), find(&mut parent, w[1]));
            if a != b {
                parent[a] = b;
            }
        }
    }
    let mut id: HashMap<usize, usize> = HashMap::new();
    let component: Vec<usize> = (0..mesh.len())
        .map(|i| {
            let r = find(&mut parent, i);
            let next = id.len();
            *id.entry(r).or_insert(next)
        })
        .collect();
    let components = id.len();
    let mut closed_component = vec![true; components];
    for e in &free_edges {
        closed_component[component[edges[e][0]]] = false;
    }
    let free_length = free_edges
        .iter()
        .map(|&(a, b)| mesh.vertices[a].distance(mesh.vertices[b]))
        .sum();
    Topology {
        loops: loops(&free_edges),
        gaps: gaps(mesh, &free_edges),
        free_length,
        area: mesh.area(),
        nonmanifold,
        free_edges,
        component,
        components,
        closed_component,
    }
}

/// Chains free edges into loops (vertex lists), walking from vertex to vertex over unused
/// free edges (a chain that cannot close, at a non-manifold vertex, ends where it stops).
fn loops(free: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut adj: HashMap<usize, Vec<(usize, usize)>> = HashMap::new();
    for (e, &(a, b)) in free.iter().enumerate() {
        adj.entry(a).or_default().push((e, b));
        adj.entry(b).or_default().push((e, a));
    }
    let mut used = vec![false; free.len()];
    let mut out = Vec::new();
    for e0 in 0..free.len() {
        if used[e0] {
            continue;
        }
        used[e0] = true;
        let (start, mut cur) = free[e0];
        let mut chain = vec![start];
        while cur != start {
            chain.push(cur);
            match adj[&cur].iter().find(|(e, _)| !used[*e]) {
                Some(&(e, v)) => {
                    used[e] = true;
                    cur = v;
                }
                None => break,
            }
        }
        out.push(chain);
    }
    out
}

/// Free edges whose end points both lie within `1e-3` of the bounding-box diagonal of another
/// free edge's end points (a seam of duplicated vertices that the reader's merge tolerance did
/// not close).
fn gaps(mesh: &Mesh, free: &[(usize, usize)]) -> Vec<Gap> {
    if free.is_empty() {
        return Vec::new();
    }
    let tol = 1e-3 * mesh.bbox_diagonal();
    if !(tol > 0.0 && tol.is_finite()) {
        return Vec::new();
    }
    let mid = |&(a, b): &(usize, usize)| 0.5 * (mesh.vertices[a] + mesh.vertices[b]);
    let key = |p: DVec3| {
        let q = (p / tol).floor();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, e) in free.iter().enumerate() {
        grid.entry(key(mid(e))).or_default().push(i);
    }
    let mut out = Vec::new();
    for (i, e) in free.iter().enumerate() {
        let (kx, ky, kz) = key(mid(e));
        let (pa, pb) = (mesh.vertices[e.0], mesh.vertices[e.1]);
        let len = pa.distance(pb);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz)) else {
                        continue;
                    };
                    for &j in list {
                        if j <= i {
                            continue;
                        }
                        let f = free[j];
                        let (qa, qb) = (mesh.vertices[f.0], mesh.vertices[f.1]);
                        let d = pa.distance(qa).max(pb.distance(qb));
                        let d2 = pa.distance(qb).max(pb.distance(qa));
                        let d = d.min(d2);
                        if d <= tol && d < 0.5 * len {
                            out.push(Gap {
                                first: *e,
                                second: f,
                                distance: d,
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

/// Winding number of `x` with respect to the panels `panels` of `mesh` (1 inside a closed,
/// outward-oriented surface, 0 outside).
pub fn winding_number(mesh: &Mesh, panels: &[usize], x: DVec3) -> f64 {
    let mut om = 0.0;
    for &i in panels {
        let n = mesh.panels[i].node_slice();
        for k in 1..n.len() - 1 {
            om += triangle_solid_angle(
                x,
                mesh.vertices[n[0]],
                mesh.vertices[n[k]],
                mesh.vertices[n[k + 1]],
            );
        }
    }
    om / (4.0 * std::f64::consts::PI)
}

/// For meshes of several closed components: the first pair where one body lies inside
/// another (`Nested`) or the two cross (`Intersecting`), tested by the winding numbers of up
/// to 64 vertices of each body with respect to each other body.
pub fn bodies_overlap(mesh: &Mesh, topo: &Topology) -> Option<MeshError> {
    if topo.components < 2 {
        return None;
    }
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); topo.components];
    for (p, &c) in topo.component.iter().enumerate() {
        members[c].push(p);
    }
    let mut verts: Vec<Vec<usize>> = vec![Vec::new(); topo.components];
    for (c, ps) in members.iter().enumerate() {
        let mut v: Vec<usize> = ps
            .iter()
            .flat_map(|&p| mesh.panels[p].node_slice().to_vec())
            .collect();
        v.sort_unstable();
        v.dedup();
        let step = (v.len() / 64).max(1);
        verts[c] = v.into_iter().step_by(step).collect();
    }
    for outer in 0..topo.components {
        if !topo.closed_component[outer] {
            continue;
        }
        for inner in 0..topo.components {
            if inner == outer {
                continue;
            }
            let (mut inside, mut outside) = (0usize, 0usize);
            for &v in &verts[inner] {
                let w = winding_number(mesh, &members[outer], mesh.vertices[v]);
                if w.abs() > 0.5 {
                    inside += 1;
                } else {
                    outside += 1;
                }
            }
            if inside > 0 && outside == 0 {
                return Some(MeshError::NestedBodies {
                    bodies: topo.components,
                    inner: members[inner][0],
                    outer: members[outer][0],
                });
            }
            if inside > 0 && outside > 0 {
                return Some(MeshError::IntersectingBodies {
                    first: members[outer][0],
                    second: members[inner][0],
                    inside,
                    tested: inside + outside,
                });
            }
        }
    }
    None
}

/// Refuses coordinates that leave too few digits: a bounding-box diagonal outside
/// `[MIN_SIZE_M, MAX_SIZE_M]`, or a centre farther than `MAX_OFFSET_RATIO` diagonals from the
/// origin. Returns the bounding-box centre and diagonal.
pub fn check_scale(mesh: &Mesh) -> Result<(DVec3, f64), MeshError> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for &v in &mesh.vertices {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let size = (hi - lo).length();
    let centre = 0.5 * (lo + hi);
    if !(size.is_finite() && (MIN_SIZE_M..=MAX_SIZE_M).contains(&size)) {
        return Err(MeshError::Scale { size });
    }
    let offset = centre.length();
    if offset > MAX_OFFSET_RATIO * size {
        return Err(MeshError::FarFromOrigin { offset, size });
    }
    Ok((centre, size))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::icosphere;

    fn without(m: &Mesh, skip: &[usize]) -> Mesh {
        let faces: Vec<Vec<usize>> = m
            .panels
            .iter()
            .enumerate()
            .filter(|(i, _)| !skip.contains(i))
            .map(|(_, p)| p.node_slice().to_vec())
            .collect();
        Mesh::new(m.vertices.clone(), &faces).unwrap()
    }

    #[test]
    fn hole_is_near_closed_and_a_disk_is_not() {
        let s = icosphere(1.0, 10).unwrap();
        let t = topology(&without(&s, &[17]));
        assert_eq!(t.free_edges.len(), 3);
        assert_eq!(t.loops.len(), 1);
        assert_eq!(t.loops[0].len(), 3);
        assert!(t.is_near_closed(), "{}", t.free_edge_ratio());
        let d = crate::open_shell::generate::disk(1.0, 8, 24, false).unwrap();
        let t = topology(&d);
        assert!(!t.is_near_closed(), "{}", t.free_edge_ratio());
        assert_eq!(t.loops.len(), 1);
        assert_eq!(t.loops[0].len(), 24);
        assert_eq!(topology(&s).free_edges.len(), 0);
    }

    #[test]
    fn nested_and_intersecting_spheres() {
        let a = icosphere(1.0, 4).unwrap();
        let join = |b: &Mesh| {
            let mut v = a.vertices.clone();
            let off = v.len();
            v.extend(&b.vertices);
            let mut f: Vec<Vec<usize>> = a.panels.iter().map(|p| p.node_slice().to_vec()).collect();
            f.extend(
                b.panels
                    .iter()
                    .map(|p| p.node_slice().iter().map(|&i| i + off).collect()),
            );
            Mesh::new(v, &f).unwrap()
        };
        let inner = icosphere(0.5, 3).unwrap();
        let m = join(&inner);
        let t = topology(&m);
        assert_eq!(t.components, 2);
        assert!(matches!(
            bodies_overlap(&m, &t),
            Some(MeshError::NestedBodies { .. })
        ));
        let m = join(&inner.translated(DVec3::new(1.0, 0.0, 0.0)));
        assert!(matches!(
            bodies_overlap(&m, &topology(&m)),
            Some(MeshError::IntersectingBodies { .. })
        ));
        let m = join(&inner.translated(DVec3::new(3.0, 0.0, 0.0)));
        assert!(bodies_overlap(&m, &topology(&m)).is_none());
    }

    #[test]
    fn scale_and_offset() {
        let s = icosphere(1.0, 2).unwrap();
        assert!(check_scale(&s).is_ok());
        assert!(matches!(
            check_scale(&s.translated(DVec3::new(1e15, 0.0, 0.0))),
            Err(MeshError::FarFromOrigin { .. })
        ));
        assert!(matches!(
            check_scale(&s.scaled(DVec3::splat(1e100))),
            Err(MeshError::Scale { .. })
        ));
        assert!(matches!(
            check_scale(&s.scaled(DVec3::splat(1e-100))),
            Err(MeshError::Scale { .. })
        ));
    }
}
