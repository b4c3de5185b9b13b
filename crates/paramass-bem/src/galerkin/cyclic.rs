//! The Galerkin doublet sheet of a mesh with an `N`-fold cyclic symmetry, by harmonics.
//!
//! # Method
//! The rotation `sigma` by `2 pi / N` about the axis maps the mesh's vertices and triangles onto
//! themselves, so the Galerkin matrix `A` of [`super`] commutes with the permutation of the
//! vertices. Vertices off the axis form orbits of `N` (`v = sigma^s r`, `r` the orbit's first
//! vertex, `s` its position); a vertex on the axis is its own orbit. The space splits into the
//! harmonics `k = 0 .. N - 1` of the rotation, spanned by `phi_r^k = sum_s w^(s k) phi_(sigma^s r)`
//! (`w = exp(2 pi i / N)`) and, for `k = 0` only, the axis vertices' own basis functions (a
//! function of harmonic `k != 0` vanishes on the axis). `A` is block diagonal in this basis
//! (the discrete Fourier transform of a block-circulant matrix; Davis, *Circulant Matrices*,
//! 1979, ch. 5). The rigid-body normal velocities carry only the harmonics `0` and `+-1`
//! (translation along and rotation about the axis are invariant; the others turn like vectors),
//! so two systems of about `n / N` unknowns are solved instead of one of `n`: harmonic 0 (real)
//! and harmonic 1 (complex Hermitian; harmonic `-1` is its conjugate).
//!
//! # Assembly
//! Every ordered pair of triangles is the image `sigma^t (T_i, T_j)` of exactly one pair whose
//! first triangle `T_i` is its orbit's representative (rotations act freely on triangles). So
//! the reduced matrices are sums over the representatives' rows only, `n_t^2 / N` pair blocks:
//! `G_k(r(u), r(w)) += blk(T_i, T_j)[u, w] w^(k (s(w) - s(u)))` for the vertices `u` of `T_i` and
//! `w` of `T_j` (`s = 0` on the axis), and `G_k c = b'_k` with
//! `b'_k(r) = (1 / N) sum_s w^(-k s) b(sigma^s r)` on free orbits and `b(v) / N` on the axis
//! [derived: `G_k` is `1 / N` of the Galerkin matrix in the basis `phi_r^k`; the axis row's
//! factor `N` is in both sides]. The solution is `x(sigma^s r) = c_0(r) + w_1 Re(w^s c_1(r))`,
//! `w_1 = 2` (`1` when `N = 2`, where harmonic 1 is its own conjugate).
//!
//! The faceting change is summed the same way over the representatives' rows and completed by
//! the rotation of the modes: about a point on the axis, the modes' densities at the image points
//! are `mu(sigma^t x) = Q_t mu(x)`, `Q_t = diag(R_t, R_t)`, so a quantity bilinear in the
//! densities over pairs of triangles is `sum_t Q_t F Q_t^T`, `F` the representatives' sum.
//! The free-edge and load terms are `O(n)` and computed on the whole mesh.

use super::*;
use crate::mesh::PointGrid;
use crate::symmetry::{harmonic_roots, nearest, rotate, rotation_columns, CyclicSymmetry};
use faer::c64;

/// The orbits of the vertices and triangles of a sheet under a cyclic symmetry.
struct Orbits {
    /// Representative triangle of each triangle orbit.
    rep_tris: Vec<usize>,
    /// For each unknown: its reduced index and its position `s` in its orbit (`0` on the axis).
    label: Vec<(usize, usize)>,
    /// Free (size-`N`) orbits of unknowns, numbered first; then the axis unknowns.
    free: usize,
    axis: usize,
}

/// The vertex permutation of `sym` (`usize::MAX` for vertices of no panel), or the first
/// vertex that does not rotate onto one.
fn vertex_map(mesh: &Mesh, sym: &CyclicSymmetry) -> Result<Vec<usize>, String> {
    let big_n = sym.order;
    let u = sym.axis.normalize_or_zero();
    if big_n < 2 || u == DVec3::ZERO {
        return Err(format!("bad symmetry (order {big_n}, axis {:?})", sym.axis));
    }
    let angle = 2.0 * PI / big_n as f64;
    let tol = sym.tolerance * mesh.bbox_diagonal().max(f64::MIN_POSITIVE);
    let grid = PointGrid::from_points(&mesh.vertices, tol);
    let nv = mesh.vertices.len();
    let mut used = vec![false; nv];
    for p in &mesh.panels {
        for &v in p.node_slice() {
            used[v] = true;
        }
    }
    let mut sigma = vec![usize::MAX; nv];
    for v in 0..nv {
        if !used[v] {
            continue;
        }
        let p = sym.origin + rotate(mesh.vertices[v] - sym.origin, u, angle);
        match nearest(&grid, tol, &mesh.vertices, p) {
            Some(w) if used[w] => sigma[v] = w,
            _ => return Err(format!("vertex {v} rotated lands on no vertex of a panel")),
        }
    }
    Ok(sigma)
}

/// A split of every quadrilateral that the rotation keeps (see [`build`]): the
/// representative of each panel orbit is split along its shorter diagonal and its images
/// along the images of that diagonal.
fn symmetric_diagonals(mesh: &Mesh, sigma: &[usize], big_n: usize) -> Result<Vec<u8>, String> {
    let key = |v: &[usize]| {
        let mut k = v.to_vec();
        k.sort_unstable();
        k
    };
    let index: std::collections::HashMap<Vec<usize>, usize> = mesh
        .panels
        .iter()
        .enumerate()
        .map(|(i, p)| (key(p.node_slice()), i))
        .collect();
    let mut diag = vec![u8::MAX; mesh.len()];
    for start in 0..mesh.len() {
        let v = mesh.panels[start].node_slice();
        if v.len() != 4 || diag[start] != u8::MAX {
            continue;
        }
        let d02 = (mesh.vertices[v[0]] - mesh.vertices[v[2]]).length();
        let d13 = (mesh.vertices[v[1]] - mesh.vertices[v[3]]).length();
        let mut pair = if d02 <= d13 {
            [v[0], v[2]]
        } else {
            [v[1], v[3]]
        };
        let mut p = start;
        for _ in 0..big_n {
            let w = mesh.panels[p].node_slice();
            let d = if pair.contains(&w[0]) && pair.contains(&w[2]) {
                0
            } else if pair.contains(&w[1]) && pair.contains(&w[3]) {
                1
            } else {
                return Err(format!("panel {p} is not the image of panel {start}"));
            };
            if diag[p] != u8::MAX && diag[p] != d {
                return Err(format!("panel {p} is its own image with another diagonal"));
            }
            diag[p] = d;
            pair = pair.map(|x| sigma[x]);
            let img: Vec<usize> = w.iter().map(|&x| sigma[x]).collect();
            let Some(&q) = index.get(&key(&img)) else {
                return Err(format!("panel {p} rotated is not a panel of the mesh"));
            };
            p = q;
        }
    }
    Ok(diag)
}

/// The orbits of the unknowns and triangles under the vertex permutation `sigma`, or why the
/// triangles do not follow it.
fn orbits(tris: &[Tri], nd: usize, sigma: &[usize], big_n: usize) -> Result<Orbits, String> {
    let nv = sigma.len();
    let dof_of = dofs_of_vertices(nv, tris);
    for v in 0..nv {
        if sigma[v] != usize::MAX && (dof_of[v] == usize::MAX) != (dof_of[sigma[v]] == usize::MAX) {
            return Err(format!(
                "vertex {v} rotates onto a different kind of vertex"
            ));
        }
    }
    // Vertex orbits: size N, or 1 on the axis.
    let mut label = vec![(usize::MAX, 0); nd];
    let mut axis_dofs = Vec::new();
    let mut free = 0;
    for v in 0..nv {
        let d = dof_of[v];
        if d == usize::MAX || label[d].0 != usize::MAX {
            continue;
        }
        if sigma[v] == v {
            label[d] = (usize::MAX - 1, 0);
            axis_dofs.push(d);
            continue;
        }
        let mut w = v;
        for s in 0..big_n {
            let dw = dof_of[w];
            if label[dw].0 != usize::MAX {
                return Err(format!("vertex {v} returns after {s} of {big_n} rotations"));
            }
            label[dw] = (free, s);
            w = sigma[w];
        }
        if w != v {
            return Err(format!(
                "vertex {v} does not return after {big_n} rotations"
            ));
        }
        free += 1;
    }
    for (i, &d) in axis_dofs.iter().enumerate() {
        label[d] = (free + i, 0);
    }
    // Triangle orbits: every triangle's image is a triangle, all orbits of size N.
    let key = |mut a: [usize; 3]| {
        a.sort_unstable();
        a
    };
    let index: std::collections::HashMap<[usize; 3], usize> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| (key(t.vid), i))
        .collect();
    let mut seen = vec![false; tris.len()];
    let mut rep_tris = Vec::with_capacity(tris.len() / big_n);
    for i in 0..tris.len() {
        if seen[i] {
            continue;
        }
        rep_tris.push(i);
        let mut j = i;
        for s in 0..big_n {
            if seen[j] {
                return Err(format!(
                    "triangle {i} returns after {s} of {big_n} rotations"
                ));
            }
            seen[j] = true;
            let img = tris[j].vid.map(|v| sigma[v]);
            let Some(&k) = index.get(&key(img)) else {
                return Err(format!(
                    "triangle {j} (panel {}) rotated is not a triangle of the mesh (split \
                     along the other diagonal?)",
                    tris[j].panel
                ));
            };
            j = k;
        }
        if j != i {
            return Err(format!(
                "triangle {i} does not return after {big_n} rotations"
            ));
        }
    }
    Ok(Orbits {
        rep_tris,
        label,
        free,
        axis: axis_dofs.len(),
    })
}

/// Estimated peak memory (bytes) of [`solve_galerkin_cyclic`] with `unknowns` unknowns,
/// `triangles` triangles and order `order`: the two reduced matrices (real and complex, about
/// `unknowns / order` square) and their factor copies, plus the per-triangle quadrature data
/// and the assembly buffers.
pub fn memory_estimate_cyclic(unknowns: usize, triangles: usize, order: usize) -> u64 {
    let m = (unknowns / order.max(1) + 2) as u64;
    (2 * 8 + 2 * 16) * m * m + 4096u64.saturating_mul(triangles as u64) + 64 * 3 * 24 * m
}

/// Solves the six rigid-body modes of an open sheet with the cyclic symmetry `sym` by the
/// Galerkin method in harmonics (module docs). Same result as [`solve_galerkin`] (to the
/// quadrature's symmetry: the dense assembly uses one ordering of each pair), in about `1 / N`
/// of its assembly time and `1 / N^2` of its memory.
///
/// # Errors
/// As [`solve_galerkin`], and [`OpenShellError::Invalid`] when the triangles (quadrilaterals
/// split along their shorter diagonal) or the vertices do not follow the rotation, or the
/// loads are not carried by the harmonics 0 and +-1.
pub fn solve_galerkin_cyclic(
    mesh: &Mesh,
    rho: f64,
    reference_point: DVec3,
    opts: &GalerkinOptions,
    sym: &CyclicSymmetry,
    memory_limit: Option<u64>,
) -> Result<GalerkinSolution, OpenShellError> {
    let big_n = sym.order;
    let not_symmetric =
        |e: String| OpenShellError::Invalid(format!("the mesh is not {big_n}-fold symmetric: {e}"));
    let sigma = vertex_map(mesh, sym).map_err(not_symmetric)?;
    let diagonal = symmetric_diagonals(mesh, &sigma, big_n).map_err(not_symmetric)?;
    let prep = Prepared::new(mesh, rho, reference_point, opts, Some(&diagonal))?;
    let tris = &prep.tris;
    let nt = tris.len();
    let needed = memory_estimate_cyclic(prep.nd, nt, big_n);
    crate::solve::check_memory(
        &format!("the {big_n}-fold cyclic Galerkin open-shell system"),
        needed,
        memory_limit,
    )?;
    let t0 = std::time::Instant::now();
    let orb = orbits(tris, prep.nd, &sigma, big_n).map_err(not_symmetric)?;
    let (mf, m0) = (orb.free, orb.free + orb.axis);
    let (w, w1) = harmonic_roots(big_n);
    // G_0 (m0 x m0, real) and G_1 (mf x mf, complex) from the representatives' rows.
    let mut g0 = vec![0.0f64; m0 * m0];
    let mut g1 = vec![c64::new(0.0, 0.0); mf * mf];
    let chunk = 64;
    for reps in orb.rep_tris.chunks(chunk) {
        type Rows = [(usize, usize, Vec<f64>, Vec<c64>); 3];
        let rows: Vec<Rows> = reps
            .par_iter()
            .map(|&i| {
                let ti = &tris[i];
                let mut rows: Rows = std::array::from_fn(|p| {
                    let d = ti.dof[p];
                    let (r, s) = if d == usize::MAX {
                        (usize::MAX, 0)
                    } else {
                        orb.label[d]
                    };
                    (r, s, vec![0.0; m0], vec![c64::new(0.0, 0.0); mf])
                });
                for (j, tj) in tris.iter().enumerate() {
                    let blk = prep.block(i, j);
                    for (q, &dw) in tj.dof.iter().enumerate() {
                        if dw == usize::MAX {
                            continue;
                        }
                        let (rw, sw) = orb.label[dw];
                        for (p, row) in rows.iter_mut().enumerate() {
                            if row.0 == usize::MAX {
                                continue;
                            }
                            let v = blk[p][q];
                            row.2[rw] += v;
                            if row.0 < mf && rw < mf {
                                row.3[rw] += w[(sw + big_n - row.1) % big_n] * v;
                            }
                        }
                    }
                }
                rows
            })
            .collect();
        for row in rows.into_iter().flatten() {
            let (r, _, r0, r1) = row;
            if r == usize::MAX {
                continue;
            }
            for (x, v) in g0[r * m0..(r + 1) * m0].iter_mut().zip(&r0) {
                *x += v;
            }
            if r < mf {
                for (x, v) in g1[r * mf..(r + 1) * mf].iter_mut().zip(&r1) {
                    *x += v;
                }
            }
        }
    }
    // Symmetric (Hermitian) parts: the assembly takes each pair in one order only.
    for i in 0..m0 {
        for j in i + 1..m0 {
            let s = 0.5 * (g0[i * m0 + j] + g0[j * m0 + i]);
            g0[i * m0 + j] = s;
            g0[j * m0 + i] = s;
        }
        if g0[i * m0 + i] == 0.0 {
            g0[i * m0 + i] = 1.0;
        }
    }
    for i in 0..mf {
        g1[i * mf + i] = c64::new(g1[i * mf + i].re, 0.0);
        for j in i + 1..mf {
            let s = (g1[i * mf + j] + g1[j * mf + i].conj()) * 0.5;
            g1[i * mf + j] = s;
            g1[j * mf + i] = s.conj();
        }
        if g1[i * mf + i].re == 0.0 {
            g1[i * mf + i] = c64::new(1.0, 0.0);
        }
    }
    // Loads about the axis point, and their harmonics.
    let origin = sym.origin;
    let b = prep.load(origin);
    let inv_n = 1.0 / big_n as f64;
    let mut b0 = Mat::<f64>::zeros(m0, 6);
    let mut b1 = Mat::<c64>::zeros(mf, 6);
    for (d, &(r, s)) in orb.label.iter().enumerate() {
        for k in 0..6 {
            b0[(r, k)] += b[(d, k)] * inv_n;
            if r < mf {
                b1[(r, k)] += w[s].conj() * (b[(d, k)] * inv_n);
            }
        }
    }
    // Guard: the loads must be their harmonics 0 and +-1 (normals that follow the rotation).
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for (d, &(r, s)) in orb.label.iter().enumerate() {
        for k in 0..6 {
            let back = if r < mf {
                b0[(r, k)] + w1 * (b1[(r, k)] * w[s]).re
            } else {
                b0[(r, k)] * big_n as f64
            };
            worst = worst.max((back - b[(d, k)]).abs());
            scale = scale.max(b[(d, k)].abs());
        }
    }
    if worst > 1e-6 * scale.max(f64::MIN_POSITIVE) + 1e3 * sym.tolerance * scale {
        return Err(OpenShellError::Invalid(format!(
            "the mesh is not {big_n}-fold symmetric: the rigid-body loads are not carried by \
             harmonics 0 and +-1 (residual {:.2e} of their largest)",
            worst / scale.max(f64::MIN_POSITIVE)
        )));
    }
    let assembly_time_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let c0 = spd_solve(g0, m0, &b0)?;
    let c1 = if mf > 0 {
        crate::solve::ComplexLu::factor(g1, mf).solve(&b1)?
    } else {
        Mat::<c64>::zeros(0, 6)
    };
    // The whole solution about the axis point.
    let mut x = Mat::<f64>::zeros(prep.nd, 6);
    for (d, &(r, s)) in orb.label.iter().enumerate() {
        for k in 0..6 {
            x[(d, k)] = if r < mf {
                c0[(r, k)] + w1 * (c1[(r, k)] * w[s]).re
            } else {
                c0[(r, k)]
            };
        }
    }
    let solve_time_s = t1.elapsed().as_secs_f64();
    let t2 = std::time::Instant::now();
    let (fr, flat_r, creases) = facet::faceting_change(
        tris,
        mesh.vertices.len(),
        &x,
        &prep.quadrature,
        prep.basis,
        rho,
        origin,
        Some(&orb.rep_tris),
    );
    // Completed by the rotated copies, then about the reference point.
    let r = reference_point - origin;
    let about = |f: [[f64; 6]; 6]| {
        AddedMass::from_matrix(rotation_sum(&f, sym.axis, big_n))
            .transfer(r)
            .m
    };
    let (faceting, flat) = (about(fr), about(flat_r));
    let faceting_time_s = t2.elapsed().as_secs_f64();
    // Coefficients and loads about the reference point (exact, linear in the modes).
    let move_rows = |m: &mut Mat<f64>| {
        for i in 0..m.nrows() {
            let mut v = [[0.0; 6]];
            for k in 0..6 {
                v[0][k] = m[(i, k)];
            }
            crate::added_mass::transfer_modes(&mut v, r);
            for k in 0..6 {
                m[(i, k)] = v[0][k];
            }
        }
    };
    let (mut x, mut b) = (x, b);
    move_rows(&mut x);
    move_rows(&mut b);
    let mut sol = prep.finish(
        mesh,
        &b,
        &x,
        rho,
        reference_point,
        opts,
        (faceting, flat, creases),
        [assembly_time_s, solve_time_s, faceting_time_s],
        needed,
    );
    sol.unknowns = m0;
    Ok(sol)
}

/// `sum_t Q_t F Q_t^T`, `Q_t = diag(R_t, R_t)`, `R_t` the rotation by `2 pi t / N` about `axis`:
/// each term is `F` in axes turned by `R_t^T` ([`AddedMass::rotate`]).
fn rotation_sum(f: &[[f64; 6]; 6], axis: DVec3, big_n: usize) -> [[f64; 6]; 6] {
    let m = AddedMass::from_matrix(*f);
    let mut out = [[0.0; 6]; 6];
    for cols in rotation_columns(axis, big_n) {
        // `rotate(q)` gives `diag(q, q)^T M diag(q, q)`; `q = R_t^T` has the columns as rows.
        let t = m.rotate(cols.map(|c| c.to_array())).m;
        for (o, v) in out.iter_mut().flatten().zip(t.iter().flatten()) {
            *o += v;
        }
    }
    out
}
