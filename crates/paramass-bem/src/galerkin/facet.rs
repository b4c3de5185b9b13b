//! The faceting error of a curved sheet, computed: the change of the Galerkin energy when the
//! flat triangles are replaced by curved (quadratic) ones through the same vertices.
//!
//! # Method
//! The Galerkin added mass is the maximum over the discrete space of the energy functional
//! `J(mu) = 2 <-g, mu> - <W mu, mu>` (its maximiser is the Galerkin solution and
//! `rho J(mu_h) = lambda_h`; module docs of [`super`]). When the geometry changes by a small
//! amount at fixed unknowns, the first-order change of the maximum is the change of `J` at the
//! fixed maximiser (the envelope theorem; it is the standard first-order shape sensitivity of a
//! Galerkin energy): `dM_jk = rho [dB_jk + dB_kj - dE_jk]`, `B_jk = <-g_j, mu_k>`,
//! `E_jk = <W mu_j, mu_k>`, both evaluated once on the flat triangles and once on the curved
//! ones with the same quadrature, so that most quadrature error cancels in the difference.
//!
//! # The curved surface
//! Vertex normals from a least-squares quadric `z = a x^2 + b x y + c y^2 + d x + e y` through
//! the vertex and its two rings of neighbours, in the frame of the area-weighted facet normal
//! (exact for quadric surfaces; for a sphere of radius `R` the slope error is `O(h^3 / R^3)`).
//! Each edge `a b` gets the midpoint `(x_a + x_b) / 2 + ((x_b - x_a) . (n_b - n_a) / 8) n_ab`
//! (`n_ab` the mean normal): the quadratic curve through `a` and `b` whose tangents are normal to
//! `n_a` and `n_b` [derived: for a circle of radius `R`, `n_b - n_a = (x_b - x_a) / R` and the
//! offset is the sagitta `l^2 / (8 R)`]. The triangle is then the 6-node quadratic triangle
//! `X(l) = sum_i l_i x_i + 4 sum_(i<j) l_i l_j d_ij`, `d_ij` the midpoint offsets
//! (Zienkiewicz & Taylor, *The Finite Element Method* vol. 1, sec. 8.8). Unknowns and weight are
//! the same functions of the barycentric coordinates; surface gradients from the dual basis of
//! the tangents `X_xi, X_eta`. A flat sheet gives zero.
//!
//! # Quadrature
//! Pairs of triangles sharing a vertex (and each triangle with itself): the outer rule of the
//! triangle, the inner integral per outer point on the three sub-triangles from the closest
//! point of the inner triangle (as the assembly's near pairs, without the sinh refinement; the
//! integrand of the difference is only weakly singular). Pairs within [`MID_RATIO`] diameters:
//! the product of the triangles' far rules. Farther pairs: one point per triangle with the
//! triangle's total weighted curls.

use super::*;

/// Pairs whose centroids are closer than this many diameters use product rules in the
/// faceting estimate; farther ones one point per triangle.
pub const MID_RATIO: f64 = 4.0;

/// The per-point data of the flat and curved geometry for the six modes.
#[derive(Clone, Copy)]
struct ModePoint {
    x: DVec3,
    xc: DVec3,
    /// Weighted curls of the six modes' densities, flat and curved.
    cf: [DVec3; 6],
    cc: [DVec3; 6],
}

/// A triangle's curved geometry: the midpoint offsets of its edges `(0,1), (1,2), (2,0)`.
#[derive(Clone, Copy)]
struct Curved {
    lift: [DVec3; 3],
}

/// Flat and curved point data at barycentric `l` of `t`: position, the three local basis
/// functions' curls (unweighted by quadrature, including the `sqrt(d)` weight) and values, and
/// the area element ratio `J_curved / J_flat`.
struct Eval {
    x: DVec3,
    xc: DVec3,
    nc: DVec3,
    curl_f: [DVec3; 3],
    curl_c: [DVec3; 3],
    val: [f64; 3],
    jac: f64,
}

fn eval(t: &Tri, cv: &Curved, l: [f64; 3], basis: Basis) -> Option<Eval> {
    let (w, _) = t.weight(l, basis);
    if w == 0.0 && basis == Basis::EdgeWeighted {
        return None;
    }
    let x = t.point(l);
    // d(l_k l_{k+1}) / d xi and / d eta, xi = l1, eta = l2, l0 = 1 - xi - eta.
    let dl_xi = [-1.0, 1.0, 0.0];
    let dl_eta = [-1.0, 0.0, 1.0];
    let mut xc = x;
    let mut t1 = t.v[1] - t.v[0];
    let mut t2 = t.v[2] - t.v[0];
    for k in 0..3 {
        let k1 = (k + 1) % 3;
        let d = cv.lift[k];
        xc += d * (4.0 * l[k] * l[k1]);
        t1 += d * (4.0 * (dl_xi[k] * l[k1] + l[k] * dl_xi[k1]));
        t2 += d * (4.0 * (dl_eta[k] * l[k1] + l[k] * dl_eta[k1]));
    }
    let cr = t1.cross(t2);
    let jc = cr.length();
    if jc.is_nan() || jc <= 0.0 {
        return None;
    }
    let nc = cr / jc;
    let (g11, g12, g22) = (t1.dot(t1), t1.dot(t2), t2.dot(t2));
    let det = g11 * g22 - g12 * g12;
    let a1 = (t1 * g22 - t2 * g12) / det;
    let a2 = (t2 * g11 - t1 * g12) / det;
    let gc: [DVec3; 3] = std::array::from_fn(|i| a1 * dl_xi[i] + a2 * dl_eta[i]);
    let (curl_f, curl_c) = match basis {
        Basis::Linear => (
            std::array::from_fn(|i| t.n.cross(t.grad[i])),
            std::array::from_fn(|i| nc.cross(gc[i])),
        ),
        Basis::EdgeWeighted => {
            let gdc = gc[0] * t.d[0] + gc[1] * t.d[1] + gc[2] * t.d[2];
            let s = 0.5 / w;
            (
                std::array::from_fn(|i| t.n.cross(t.grad_d * (s * l[i]) + t.grad[i] * w)),
                std::array::from_fn(|i| nc.cross(gdc * (s * l[i]) + gc[i] * w)),
            )
        }
    };
    let val = std::array::from_fn(|i| w * l[i]);
    Some(Eval {
        x,
        xc,
        nc,
        curl_f,
        curl_c,
        val,
        jac: jc / (2.0 * t.area),
    })
}

/// Coefficients of the six modes at the three vertices of `t`.
fn coeffs(t: &Tri, x: &Mat<f64>) -> [[f64; 6]; 3] {
    std::array::from_fn(|k| {
        let d = t.dof[k];
        if d == usize::MAX {
            [0.0; 6]
        } else {
            std::array::from_fn(|m| x[(d, m)])
        }
    })
}

fn mode_point(e: &Eval, c: &[[f64; 6]; 3], a: f64) -> ModePoint {
    let ac = a * e.jac;
    ModePoint {
        x: e.x,
        xc: e.xc,
        cf: std::array::from_fn(|m| {
            (e.curl_f[0] * c[0][m] + e.curl_f[1] * c[1][m] + e.curl_f[2] * c[2][m]) * a
        }),
        cc: std::array::from_fn(|m| {
            (e.curl_c[0] * c[0][m] + e.curl_c[1] * c[1][m] + e.curl_c[2] * c[2][m]) * ac
        }),
    }
}

/// A crease of a sheet: an interior edge whose two triangles' normals differ by more than
/// [`CREASE_DEG`](crate::mesh::normals::CREASE_DEG), or, away from the free edge, by more than
/// [`SEAM_MIN_DEG`] with a bend (the angle over the two centroids' distance across the edge,
/// an estimate of the normal curvature across it) above [`SEAM_RATIO`] times the largest bend
/// across the other edges of the two triangles (diagonals of split quadrilaterals, which may be
/// flat at any resolution, give no reference). The second rule finds the
/// seams of a gored canopy (about 17 degrees between gores whose panels meet at 1-4 degrees
/// inside; a seam's angle does not fall with refinement, so its bend grows like `1 / h`), while on
/// a smooth sheet the bends of neighbouring edges are alike. Checked: no edge of the 66 survey
/// meshes of `mesh::families` (6 sheets x 11 families, seed 11) at about 500, 1000 and 3000
/// panels is a crease by it (tests `galerkin_sheet.rs`); the 20-gore canopy of `paramass canopy
/// --gores 20` has its seams found (crates/paramass/tests/open_symmetry.rs). Edges at the free
/// edge are left out because the triangles there have too few interior neighbours to compare
/// with (the last seam edge at the skirt is kept smooth).
pub const SEAM_RATIO: f64 = 3.0;
/// See [`SEAM_RATIO`], degrees.
pub const SEAM_MIN_DEG: f64 = 4.0;

/// The vertex normal at each corner of each triangle, of the smooth surface through the
/// vertices on the triangle's own side of any crease ([`SEAM_RATIO`]): the mesh is cut along
/// its creases (each crease vertex split into one copy per side) and the quadric normals of
/// [`crate::mesh::normals`] are fitted on the cut mesh, so that the faceting change neither
/// rounds a seam off nor takes a seam's kink for curvature. Also returns the number of creased
/// edges.
pub(super) fn corner_normals(tris: &[Tri], nv: usize) -> (Vec<[DVec3; 3]>, usize) {
    use std::collections::{HashMap, HashSet};
    let key = |a: usize, b: usize| (a.min(b), a.max(b));
    let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            edges
                .entry(key(t.vid[k], t.vid[(k + 1) % 3]))
                .or_default()
                .push(i);
        }
    }
    let angle = |e: &(usize, usize)| -> Option<f64> {
        match edges.get(e).map(|v| &v[..]) {
            Some([i, j]) => Some(tris[*i].n.angle_between(tris[*j].n)),
            _ => None,
        }
    };
    let mut vpos = vec![DVec3::ZERO; nv];
    for t in tris {
        for k in 0..3 {
            vpos[t.vid[k]] = t.v[k];
        }
    }
    let pos_of = |v: usize| vpos[v];
    // The normal curvature across an edge: its angle over the distance between the centroids
    // (none for the diagonal of a split quadrilateral, which may be flat at any resolution).
    let bend = |e: &(usize, usize)| -> Option<f64> {
        match edges.get(e).map(|v| &v[..]) {
            Some([i, j]) if tris[*i].panel != tris[*j].panel => {
                // the centroids' distance across the edge (not along it)
                let t = (pos_of(e.1) - pos_of(e.0)).normalize_or_zero();
                let dc = tris[*j].centroid - tris[*i].centroid;
                let d = (dc - t * dc.dot(t)).length();
                (d > 0.0).then(|| tris[*i].n.angle_between(tris[*j].n) / d)
            }
            _ => None,
        }
    };
    let (hard, soft) = (
        crate::mesh::normals::CREASE_DEG.to_radians(),
        SEAM_MIN_DEG.to_radians(),
    );
    // Vertices on the free edge: edges there are not taken for seams (the triangles along a
    // free edge have too few interior neighbours to compare with).
    let mut on_free = vec![false; nv];
    for (&(a, b), ts) in &edges {
        if ts.len() == 1 {
            on_free[a] = true;
            on_free[b] = true;
        }
    }
    let mut crease: HashSet<(usize, usize)> = HashSet::new();
    for e in edges.keys() {
        let Some(th) = angle(e) else { continue };
        if th <= soft || (th <= hard && (on_free[e.0] || on_free[e.1])) {
            continue;
        }
        let others: Vec<f64> = edges[e]
            .iter()
            .flat_map(|&i| (0..3).map(move |k| (i, k)))
            .map(|(i, k)| key(tris[i].vid[k], tris[i].vid[(k + 1) % 3]))
            .filter(|f| f != e)
            .filter_map(|f| bend(&f))
            .collect();
        let largest = others.iter().fold(0.0f64, |a, &b| a.max(b));
        let seam = !others.is_empty() && bend(e).is_some_and(|b| b > SEAM_RATIO * largest);
        if th > hard || seam {
            crease.insert(*e);
        }
    }
    // Cut along the creases: the corners of a vertex's fan joined across non-crease edges keep
    // one id; each further side gets a new one.
    let mut corner_id: Vec<[usize; 3]> = tris.iter().map(|t| t.vid).collect();
    let mut pos: Vec<DVec3> = vec![DVec3::ZERO; nv];
    for t in tris {
        for k in 0..3 {
            pos[t.vid[k]] = t.v[k];
        }
    }
    if !crease.is_empty() {
        // The triangles around each crease vertex.
        let mut fan: Vec<Vec<usize>> = vec![Vec::new(); nv];
        let on_crease: HashSet<usize> = crease.iter().flat_map(|&(a, b)| [a, b]).collect();
        for (i, t) in tris.iter().enumerate() {
            for &v in &t.vid {
                if on_crease.contains(&v) {
                    fan[v].push(i);
                }
            }
        }
        for (v, members) in fan.iter().enumerate() {
            if members.is_empty() {
                continue;
            }
            let mut side: HashMap<usize, usize> = HashMap::new();
            let mut sides = 0;
            for &start in members {
                if side.contains_key(&start) {
                    continue;
                }
                let id = if sides == 0 {
                    v
                } else {
                    pos.push(pos[v]);
                    pos.len() - 1
                };
                sides += 1;
                side.insert(start, id);
                let mut stack = vec![start];
                while let Some(c) = stack.pop() {
                    for &w in &tris[c].vid {
                        let e = key(v, w);
                        if w == v || crease.contains(&e) {
                            continue;
                        }
                        for &d in &edges[&e] {
                            if let std::collections::hash_map::Entry::Vacant(x) = side.entry(d) {
                                x.insert(id);
                                stack.push(d);
                            }
                        }
                    }
                }
            }
            for (&t, &id) in &side {
                let k = tris[t].vid.iter().position(|&x| x == v).unwrap_or(0);
                corner_id[t][k] = id;
            }
        }
    }
    let normals = crate::mesh::normals::quadric_vertex_normals(
        &pos,
        tris.iter()
            .zip(&corner_id)
            .map(|(t, ids)| (&ids[..], t.n, t.area)),
    );
    (
        corner_id
            .iter()
            .map(|ids| ids.map(|i| normals[i]))
            .collect(),
        crease.len(),
    )
}

/// The first-order change of the 6x6 matrix from the flat triangles to the curved surface
/// through the vertices (module docs), for the solved coefficients `x` (unknowns x 6), the
/// flat-geometry energy `rho E` (6 x 6) by the same quadrature, and the number of crease edges
/// kept sharp ([`corner_normals`]).
///
/// `rows`: `None` sums every pair of triangles (each unordered pair once, doubled); `Some(r)`
/// sums only the ordered pairs whose first triangle is in `r` (one triangle of each orbit of a
/// cyclic symmetry; the caller adds the rotated copies).
#[allow(clippy::too_many_arguments)]
pub(super) fn faceting_change(
    tris: &[Tri],
    nv: usize,
    x: &Mat<f64>,
    q: &Quadrature,
    basis: Basis,
    rho: f64,
    reference_point: DVec3,
    rows: Option<&[usize]>,
) -> ([[f64; 6]; 6], [[f64; 6]; 6], usize) {
    let (corner, creases) = corner_normals(tris, nv);
    let curved: Vec<Curved> = tris
        .iter()
        .enumerate()
        .map(|(ti, t)| Curved {
            lift: std::array::from_fn(|k| {
                let (na, nb) = (corner[ti][k], corner[ti][(k + 1) % 3]);
                let nm = (na + nb).normalize_or_zero();
                nm * crate::mesh::normals::edge_sagitta(t.v[k], t.v[(k + 1) % 3], na, nb)
            }),
        })
        .collect();
    if curved
        .iter()
        .all(|c| c.lift.iter().all(|d| d.length_squared() == 0.0))
    {
        return ([[0.0; 6]; 6], [[0.0; 6]; 6], creases);
    }
    let coef: Vec<[[f64; 6]; 3]> = tris.iter().map(|t| coeffs(t, x)).collect();
    // Points of each triangle (the assembly's far rule) and the load term.
    let per_tri: Vec<(Vec<ModePoint>, [[f64; 6]; 6])> = tris
        .par_iter()
        .enumerate()
        .map(|(i, t)| {
            let mut pts = Vec::new();
            let mut db = [[0.0; 6]; 6];
            for (l, wq) in rule_points(t, q.far, basis, q.edge_extra) {
                let Some(e) = eval(t, &curved[i], l, basis) else {
                    continue;
                };
                let a = wq * t.area;
                pts.push(mode_point(&e, &coef[i], a));
                // B_jk = <-g_j, mu_k>, curved minus flat
                let gf = generalised_normal(e.x, t.n, reference_point);
                let gc = generalised_normal(e.xc, e.nc, reference_point);
                let mu: [f64; 6] = std::array::from_fn(|m| {
                    e.val[0] * coef[i][0][m] + e.val[1] * coef[i][1][m] + e.val[2] * coef[i][2][m]
                });
                for j in 0..6 {
                    for k in 0..6 {
                        db[j][k] -= (gc[j] * e.jac - gf[j]) * mu[k] * a;
                    }
                }
            }
            (pts, db)
        })
        .collect();
    let pts: Vec<&Vec<ModePoint>> = per_tri.iter().map(|p| &p.0).collect();
    let total: Vec<ModePoint> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let c = [1.0 / 3.0; 3];
            let (xf, xc) = match eval(t, &curved[i], c, basis) {
                Some(e) => (e.x, e.xc),
                None => (t.centroid, t.centroid),
            };
            let mut mp = ModePoint {
                x: xf,
                xc,
                cf: [DVec3::ZERO; 6],
                cc: [DVec3::ZERO; 6],
            };
            for p in pts[i] {
                for m in 0..6 {
                    mp.cf[m] += p.cf[m];
                    mp.cc[m] += p.cc[m];
                }
            }
            mp
        })
        .collect();
    // Triangles sharing a vertex.
    let mut vt: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for (i, t) in tris.iter().enumerate() {
        for &v in &t.vid {
            vt[v].push(i);
        }
    }
    let inner = Gauss::new(q.near_inner_plain, false);
    let inner_edge = Gauss::new(q.near_inner_plain + 2, true);
    let all: Vec<usize>;
    let (row_list, upper) = match rows {
        Some(r) => (r, false),
        None => {
            all = (0..tris.len()).collect();
            (&all[..], true)
        }
    };
    // Pairs not sharing a vertex: with `upper` only j > i, counted twice (the sum is symmetric).
    let twice = if upper { 2.0 } else { 1.0 };
    let de: [[f64; 6]; 12] = row_list
        .par_iter()
        .map(|&i| {
            let ti = &tris[i];
            let mut adj: Vec<usize> = ti.vid.iter().flat_map(|&v| vt[v].iter().copied()).collect();
            adj.sort_unstable();
            adj.dedup();
            let mut e = [[0.0; 6]; 12];
            // adjacent pairs (ordered): singular inner integral
            for &j in &adj {
                let tj = &tris[j];
                let g = if tj.touches_edge(basis) {
                    &inner_edge
                } else {
                    &inner
                };
                for p in pts[i] {
                    let (vf, vc) = inner_potential(tj, &curved[j], &coef[j], p, g, basis);
                    add_products(&mut e, &p.cf, &vf, -1.0);
                    add_products(&mut e, &p.cc, &vc, 1.0);
                }
            }
            // the rest, j > i, counted twice (symmetric)
            let mut vf_far = [DVec3::ZERO; 6];
            let mut vc_far = [DVec3::ZERO; 6];
            let ci = &total[i];
            for j in (if upper { i + 1 } else { 0 })..tris.len() {
                if adj.binary_search(&j).is_ok() {
                    continue;
                }
                let tj = &tris[j];
                let dist = (ti.centroid - tj.centroid).length();
                if dist < MID_RATIO * ti.diam.max(tj.diam) {
                    for p in pts[i] {
                        let mut vf = [DVec3::ZERO; 6];
                        let mut vc = [DVec3::ZERO; 6];
                        for r in pts[j] {
                            let (kf, kc) =
                                (1.0 / (p.x - r.x).length(), 1.0 / (p.xc - r.xc).length());
                            for m in 0..6 {
                                vf[m] += r.cf[m] * kf;
                                vc[m] += r.cc[m] * kc;
                            }
                        }
                        add_products(&mut e, &p.cf, &vf, -twice);
                        add_products(&mut e, &p.cc, &vc, twice);
                    }
                } else {
                    let cj = &total[j];
                    let (kf, kc) = (1.0 / (ci.x - cj.x).length(), 1.0 / (ci.xc - cj.xc).length());
                    for m in 0..6 {
                        vf_far[m] += cj.cf[m] * kf;
                        vc_far[m] += cj.cc[m] * kc;
                    }
                }
            }
            add_products(&mut e, &ci.cf, &vf_far, -twice);
            add_products(&mut e, &ci.cc, &vc_far, twice);
            e
        })
        .reduce(
            || [[0.0; 6]; 12],
            |mut a, b| {
                for j in 0..12 {
                    for k in 0..6 {
                        a[j][k] += b[j][k];
                    }
                }
                a
            },
        );
    let mut db = [[0.0; 6]; 6];
    for &i in row_list {
        let d = &per_tri[i].1;
        for j in 0..6 {
            for k in 0..6 {
                db[j][k] += d[j][k];
            }
        }
    }
    let inv4pi = 1.0 / (4.0 * PI);
    (
        std::array::from_fn(|j| {
            std::array::from_fn(|k| {
                let ee = 0.5 * (de[j][k] + de[k][j]) * inv4pi;
                rho * (db[j][k] + db[k][j] - ee)
            })
        }),
        std::array::from_fn(|j| std::array::from_fn(|k| rho * de[6 + j][k] * inv4pi)),
        creases,
    )
}

/// `e[j][k] += s c_j . v_k` (rows 0-5: curved minus flat); for the flat part (`s < 0`) also
/// `e[6 + j][k] -= s c_j . v_k` (the flat energy alone).
#[inline]
fn add_products(e: &mut [[f64; 6]; 12], c: &[DVec3; 6], v: &[DVec3; 6], s: f64) {
    for j in 0..6 {
        for k in 0..6 {
            let p = c[j].dot(v[k]);
            e[j][k] += s * p;
            if s < 0.0 {
                e[6 + j][k] -= s * p;
            }
        }
    }
}

/// Barycentric points and weights (summing to 1) of the far rule of `t` (as `Tri::rule`).
fn rule_points(t: &Tri, n: usize, basis: Basis, extra: usize) -> Vec<([f64; 3], f64)> {
    let edge = t.touches_edge(basis);
    let n = if edge { n + extra } else { n };
    let apex = (0..3)
        .max_by(|&a, &b| t.d[a].total_cmp(&t.d[b]))
        .unwrap_or(0);
    let perm = [apex, (apex + 1) % 3, (apex + 2) % 3];
    let base = if edge {
        collapsed_rule(n, true)
    } else {
        symmetric_rule(n)
    };
    base.into_iter()
        .map(|(lr, w)| {
            let mut l = [0.0; 3];
            for k in 0..3 {
                l[perm[k]] = lr[k];
            }
            (l, w)
        })
        .collect()
}

/// `int_T C_m(y) / |x - y| dy` for the six modes, flat and curved, at the outer point `p`, by
/// the Duffy rule on the sub-triangles from the closest point of `t` to `p.x`.
fn inner_potential(
    t: &Tri,
    cv: &Curved,
    c: &[[f64; 6]; 3],
    p: &ModePoint,
    g: &Gauss,
    basis: Basis,
) -> ([DVec3; 6], [DVec3; 6]) {
    let ls = t.closest_bary(p.x);
    let mut vf = [DVec3::ZERO; 6];
    let mut vc = [DVec3::ZERO; 6];
    for e in 0..3 {
        let (a, b) = (e, (e + 1) % 3);
        let xs = t.point(ls);
        let sub = 0.5 * (t.v[a] - xs).cross(t.v[b] - xs).length();
        if sub <= 1e-13 * t.area {
            continue;
        }
        for &(u, ju, wu) in &g.smooth {
            for &(v, jv, wv) in &g.smooth {
                let mut l = [ls[0] * (1.0 - u), ls[1] * (1.0 - u), ls[2] * (1.0 - u)];
                l[a] += u * (1.0 - v);
                l[b] += u * v;
                let Some(ev) = eval(t, cv, l, basis) else {
                    continue;
                };
                let rf = (p.x - ev.x).length();
                let rc = (p.xc - ev.xc).length();
                if rf == 0.0 || rc == 0.0 {
                    continue;
                }
                let wgt = 2.0 * u * ju * wu * jv * wv * sub;
                let mp = mode_point(&ev, c, wgt);
                let (kf, kc) = (1.0 / rf, 1.0 / rc);
                for m in 0..6 {
                    vf[m] += mp.cf[m] * kf;
                    vc[m] += mp.cc[m] * kc;
                }
            }
        }
    }
    (vf, vc)
}
