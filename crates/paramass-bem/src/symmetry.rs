//! Cyclic (N-fold rotational) symmetry of open shells: the block-circulant doublet-sheet solver.
//!
//! A gored canopy of `N` identical gores (or any mesh that a rotation by `2 pi / N` about an axis
//! maps onto itself) has a block-circulant influence matrix. Order the panels as `N` copies of a
//! fundamental sector of `m` panels, panel `(g, i)` being the image of sector panel `(0, i)` under
//! the rotation `R^g`. The kernel of [`crate::open_shell`] (the velocity of a vortex ring, Katz &
//! Plotkin, *Low-Speed Aerodynamics*, 2nd ed., eq. 10.115, projected on the collocation normal)
//! is invariant under a common rotation of the collocation point, its normal and the ring, so
//!
//! `A_{(g,i),(h,j)} = B_{(h-g) mod N}(i, j)`, with `B_d(i, j) = A_{(0,i),(d,j)}`:
//!
//! only the first block row (`m x N m` entries) is needed. A block-circulant matrix is
//! block-diagonalised by the discrete Fourier transform over the sector index (Davis,
//! *Circulant Matrices*, 2nd ed., 1994, sec. 5.6, theorem 5.6.4): with `w = exp(2 pi i / N)`,
//!
//! `x_g = sum_k X_k w^(k g)`, `b_g = sum_k b_k w^(k g)`, `b_k = (1/N) sum_g b_g w^(-k g)`,
//!
//! the `N m` system `A x = b` splits into `N` independent complex `m x m` systems
//!
//! `C_k X_k = b_k`, `C_k = sum_d B_d w^(k d)`.
//!
//! The data are real, so `C_{-k} = conj(C_k)` and `X_{-k} = conj(X_k)` (Davis sec. 3.2): only
//! `k = 0 ..= N/2` would ever be needed. Far fewer are: the generalised normals of the six
//! rigid-body modes (`n` and `r x n`) are components of vectors that rotate with the mesh, so
//! [derived] the axial components (axial translation, roll) live in harmonic 0 and the lateral
//! ones (sway, heave, pitch, yaw) in harmonics `+-1`, for any reference point (an off-axis
//! reference point adds `(p_axis - p_ref) x n`, again components of `n`). The solver therefore
//! assembles the first block row once, row by row, accumulates only `C_0` (real) and `C_1`
//! (complex) without storing the row, and solves two `m x m` systems: `O(N m^2)` kernel
//! evaluations, `O(m^3)` flops and `O(m^2)` memory instead of `O(N^2 m^2)`, `O(N^3 m^3)` and
//! `O(N^2 m^2)`. The RHS is checked to contain nothing outside those harmonics (a guard against
//! a mesh whose panels match but whose normals do not).
//!
//! Results equal [`solve_open`](crate::open_shell::solve_open) on the same mesh up to round-off
//! and the symmetry tolerance (the tests check `1e-9` relative).

use std::f64::consts::PI;

use faer::{c64, Mat};
use glam::DVec3;
use rayon::prelude::*;

use crate::mesh::{Mesh, PointGrid};
use crate::open_shell::{
    added_mass_of_sheet, apply_edge_treatment, doublet_panel_velocity, generalised_normal,
    validate_sheet, EdgeTreatment, OpenShellError, OpenSolution,
};
use crate::solve::{check_memory, lu_solve};

/// A rotation axis and the order `N` of a cyclic symmetry about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CyclicSymmetry {
    /// Number of identical sectors (gores), `>= 2`.
    pub order: usize,
    /// A point on the axis.
    pub origin: DVec3,
    /// Axis direction (need not be unit length; positive rotation by the right-hand rule).
    pub axis: DVec3,
    /// Matching tolerance, relative to the mesh's bounding-box diagonal (default `1e-7`).
    pub tolerance: f64,
}

impl CyclicSymmetry {
    /// `order`-fold symmetry about the x axis through the origin (the canopy convention of
    /// `paramass`: symmetry axis x), tolerance `1e-7`.
    pub fn about_x(order: usize) -> Self {
        CyclicSymmetry {
            order,
            origin: DVec3::ZERO,
            axis: DVec3::X,
            tolerance: 1e-7,
        }
    }
}

/// The panel ordering of a verified cyclic symmetry: `sector[g][i]` is the mesh index of the
/// image of fundamental-sector panel `i` under the rotation by `g * 2 pi / N`.
#[derive(Debug, Clone, PartialEq)]
pub struct SectorOrdering {
    /// The symmetry that was verified.
    pub symmetry: CyclicSymmetry,
    /// Panels per sector, `m = n / N`.
    pub sector_size: usize,
    /// `sector[g][i]`, `N` rows of `m` mesh panel indices.
    pub sector: Vec<Vec<usize>>,
    /// The permutation: `rotated[p]` is the panel that panel `p` is carried onto by one rotation.
    pub rotated: Vec<usize>,
}

/// The harmonics of an `N`-fold symmetry: the roots of unity `w^g = exp(2 pi i g / N)`,
/// `g = 0 .. N - 1`, and the weight `w_1` of harmonic 1 in the real reconstruction
/// `x_g = X_0 + w_1 Re(w^g X_1)` of data carried by the harmonics 0 and +-1: 2 (harmonic -1 is
/// the conjugate of +1 for real data), 1 for `N = 2` (harmonic 1 is real, its own conjugate).
/// Shared by the three solvers in harmonics (constant doublets here, [`crate::galerkin`],
/// [`crate::formulation::cyclic`]).
pub(crate) fn harmonic_roots(order: usize) -> (Vec<c64>, f64) {
    let w = (0..order)
        .map(|g| {
            let (s, c) = (2.0 * PI * g as f64 / order as f64).sin_cos();
            c64::new(c, s)
        })
        .collect();
    (w, if order == 2 { 1.0 } else { 2.0 })
}

/// The rotations `R_g` by `2 pi g / N` about `axis` (`g = 0 .. N - 1`), each as the images of
/// the unit vectors (its columns).
pub(crate) fn rotation_columns(axis: DVec3, order: usize) -> Vec<[DVec3; 3]> {
    let u = axis.normalize_or_zero();
    (0..order)
        .map(|g| {
            let a = 2.0 * PI * g as f64 / order as f64;
            [DVec3::X, DVec3::Y, DVec3::Z].map(|e| rotate(e, u, a))
        })
        .collect()
}

/// Rotation by `angle` about the unit axis `u` (Rodrigues' formula).
pub(crate) fn rotate(v: DVec3, u: DVec3, angle: f64) -> DVec3 {
    let (s, c) = angle.sin_cos();
    v * c + u.cross(v) * s + u * (u.dot(v) * (1.0 - c))
}

/// The nearest of `points` within `cell` of `p` among those stored in `grid` (cells of side
/// `cell`), if any.
pub(crate) fn nearest(grid: &PointGrid, cell: f64, points: &[DVec3], p: DVec3) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for i in grid.near(p) {
        let d = points[i].distance(p);
        if d <= cell && best.is_none_or(|(_, bd)| d < bd) {
            best = Some((i, d));
        }
    }
    best.map(|(i, _)| i)
}

/// Verifies that `symmetry` maps `mesh` onto itself and builds the sector ordering.
///
/// Check: for every panel, the centroid rotated by `2 pi / N` about the axis coincides (within
/// `tolerance` times the bounding-box diagonal) with another panel's centroid, that panel's
/// normal is the rotated normal, its area is the same, and every rotated corner is one of its
/// corners. The map must be a permutation whose orbits all have exactly `N` panels (no panel
/// may be its own image: a panel centred on the axis, such as an `N`-gon vent cap, cannot be
/// assigned to one sector).
///
/// # Errors
/// [`OpenShellError::Invalid`] naming the first panel that fails, or the parameter that is out
/// of range.
pub fn sector_ordering(
    mesh: &Mesh,
    symmetry: &CyclicSymmetry,
) -> Result<SectorOrdering, OpenShellError> {
    let n_order = symmetry.order;
    if n_order < 2 {
        return Err(OpenShellError::Invalid(format!(
            "symmetry order {n_order} must be >= 2"
        )));
    }
    let len = symmetry.axis.length();
    if !(len.is_finite() && len > 0.0 && symmetry.origin.is_finite()) {
        return Err(OpenShellError::Invalid(
            "the symmetry axis must be a finite non-zero vector through a finite point".into(),
        ));
    }
    if !(symmetry.tolerance.is_finite() && symmetry.tolerance > 0.0 && symmetry.tolerance < 0.1) {
        return Err(OpenShellError::Invalid(format!(
            "symmetry tolerance {} must be in (0, 0.1)",
            symmetry.tolerance
        )));
    }
    let n = mesh.len();
    if n == 0 {
        return Err(OpenShellError::Invalid("the mesh has no panels".into()));
    }
    if !n.is_multiple_of(n_order) {
        return Err(OpenShellError::Invalid(format!(
            "the mesh is not {n_order}-fold symmetric: {n} panels are not a multiple of {n_order}"
        )));
    }
    let u = symmetry.axis / len;
    let angle = 2.0 * PI / n_order as f64;
    let tol = symmetry.tolerance * mesh.bbox_diagonal().max(f64::MIN_POSITIVE);
    let centroids: Vec<DVec3> = mesh.panels.iter().map(|p| p.centroid).collect();
    let grid = PointGrid::from_points(&centroids, tol);
    let rot = |v: DVec3| symmetry.origin + rotate(v - symmetry.origin, u, angle);
    let mut rotated = vec![usize::MAX; n];
    let mut hit = vec![false; n];
    for (p, panel) in mesh.panels.iter().enumerate() {
        let c = rot(panel.centroid);
        let Some(q) = nearest(&grid, tol, &centroids, c) else {
            return Err(OpenShellError::Invalid(format!(
                "the mesh is not {n_order}-fold symmetric about the axis {:?} through {:?}: panel \
                 {p} (centroid {:?}) rotated by 360/{n_order} deg lands on no panel centroid \
                 (tolerance {tol:.3e} m)",
                symmetry.axis, symmetry.origin, panel.centroid
            )));
        };
        let other = &mesh.panels[q];
        // Normals and areas agree to round-off plus what the position tolerance allows (a
        // mesh stored in single precision, e.g. STL, is symmetric only to about 1e-7).
        let d = panel.diameter.max(f64::MIN_POSITIVE);
        let normal_ok =
            (rotate(panel.normal, u, angle) - other.normal).length() <= 1e-6 + 4.0 * tol / d;
        let area_ok =
            (panel.area - other.area).abs() <= 1e-6 * panel.area.max(other.area) + 4.0 * tol * d;
        let corners_ok = panel.n_nodes == other.n_nodes
            && panel.node_slice().iter().all(|&a| {
                let ra = rot(mesh.vertices[a]);
                other
                    .node_slice()
                    .iter()
                    .any(|&b| mesh.vertices[b].distance(ra) <= tol)
            });
        if !(normal_ok && area_ok && corners_ok) {
            return Err(OpenShellError::Invalid(format!(
                "the mesh is not {n_order}-fold symmetric: panel {p} rotated by 360/{n_order} deg \
                 has the centroid of panel {q} but not its {}",
                if !corners_ok {
                    "corners"
                } else if !normal_ok {
                    "normal (orientation)"
                } else {
                    "area"
                }
            )));
        }
        if hit[q] {
            return Err(OpenShellError::Invalid(format!(
                "the mesh is not {n_order}-fold symmetric: two panels rotate onto panel {q} \
                 (duplicate panels?)"
            )));
        }
        hit[q] = true;
        rotated[p] = q;
    }
    let m = n / n_order;
    let mut sector = vec![Vec::with_capacity(m); n_order];
    let mut assigned = vec![false; n];
    for start in 0..n {
        if assigned[start] {
            continue;
        }
        let mut p = start;
        for (g, row) in sector.iter_mut().enumerate() {
            if assigned[p] {
                return Err(OpenShellError::Invalid(format!(
                    "panel {start} returns to itself after {g} of {n_order} rotations: every \
                     panel must have {n_order} distinct images (a panel centred on the axis \
                     cannot belong to one sector)"
                )));
            }
            assigned[p] = true;
            row.push(p);
            p = rotated[p];
        }
        if p != start {
            return Err(OpenShellError::Invalid(format!(
                "panel {start} does not return to itself after {n_order} rotations"
            )));
        }
    }
    Ok(SectorOrdering {
        symmetry: *symmetry,
        sector_size: m,
        sector,
        rotated,
    })
}

/// The largest order `N <= max_order` (dividing the panel count) for which [`sector_ordering`]
/// succeeds about the given axis, with tolerance `1e-7`; `None` if there is none (`N >= 2`).
pub fn detect_order(mesh: &Mesh, origin: DVec3, axis: DVec3, max_order: usize) -> Option<usize> {
    (2..=max_order.min(mesh.len())).rev().find(|&order| {
        mesh.len().is_multiple_of(order)
            && sector_ordering(
                mesh,
                &CyclicSymmetry {
                    order,
                    origin,
                    axis,
                    tolerance: 1e-7,
                },
            )
            .is_ok()
    })
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations (Golub & Van Loan,
/// *Matrix Computations*, 4th ed., sec. 8.5): eigenvalues and unit eigenvectors (columns).
#[allow(clippy::needless_range_loop)] // row and column rotations of a 3x3 matrix
fn symmetric_eigen3(mut a: [[f64; 3]; 3]) -> ([f64; 3], [DVec3; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-15 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let vec = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]);
    ([a[0][0], a[1][1], a[2][2]], [vec(0), vec(1), vec(2)])
}

/// Finds a cyclic symmetry of `mesh` by itself: the axis through the area centroid of the
/// panels along an eigenvector of their second-moment tensor `sum A (c - c0)(c - c0)^T` (a
/// mesh with an `N >= 3`-fold symmetry has its axis as an eigenvector, the other two
/// eigenvalues equal), tried in the order of how equal the other two are, then the coordinate
/// axes; for each axis the orders `N` that divide the panel count, largest first, verified by
/// [`sector_ordering`] with `tolerance` (relative to the bounding-box diagonal; `1e-5` suits
/// single-precision files). Returns the largest order found on the best axis, `None` if none.
pub fn detect_cyclic(mesh: &Mesh, tolerance: f64, max_order: usize) -> Option<CyclicSymmetry> {
    let n = mesh.len();
    if n < 2 {
        return None;
    }
    let (c0, l, e) = second_moments(mesh)?;
    let lmax = l
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut axes: Vec<(f64, DVec3)> = (0..3)
        .map(|k| {
            let (a, b) = (l[(k + 1) % 3], l[(k + 2) % 3]);
            ((a - b).abs() / lmax, e[k])
        })
        .collect();
    axes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut candidates: Vec<DVec3> = axes.into_iter().map(|(_, a)| a).collect();
    candidates.extend([DVec3::X, DVec3::Y, DVec3::Z]);
    let mut divisors: Vec<usize> = (2..=max_order.min(n))
        .filter(|d| n.is_multiple_of(*d))
        .collect();
    divisors.reverse();
    for axis in candidates {
        for &order in &divisors {
            let s = CyclicSymmetry {
                order,
                origin: c0,
                axis,
                tolerance,
            };
            if sector_ordering(mesh, &s).is_ok() {
                return Some(s);
            }
        }
    }
    None
}

/// Estimated peak memory (bytes) of [`solve_open_symmetric`] for `n` panels in `order` sectors
/// (`m = n / order`): the real `C_0` and complex `C_1` (`8 m^2 + 16 m^2`), the copies faer's LU
/// makes of them (the same again), plus about 1 KiB per panel for geometry and results.
pub fn memory_estimate_symmetric(n: usize, order: usize) -> u64 {
    let m = (n / order.max(1)) as u64;
    48u64
        .saturating_mul(m)
        .saturating_mul(m)
        .saturating_add(1024u64.saturating_mul(n as u64))
}

/// Solves the doublet-sheet problem of [`solve_open`](crate::open_shell::solve_open) on a mesh
/// with the cyclic symmetry `symmetry`, by the block-circulant method of the module
/// documentation. Same inputs, same edge treatment (the free-edge inset is applied first; it
/// keeps the symmetry) and the same [`OpenSolution`], in the mesh's panel order.
///
/// Assumptions: the mesh (after the inset) is mapped onto itself by the rotation (verified by
/// [`sector_ordering`]); the harmonic-0 and harmonic-1 matrices `C_0`, `C_1` are non-singular
/// (they are whenever the dense matrix is, being diagonal blocks of its Fourier transform).
///
/// # Errors
/// [`OpenShellError::Invalid`] for bad inputs or a mesh without the symmetry,
/// [`OpenShellError::Solve`] for a singular system or when the estimate
/// [`memory_estimate_symmetric`] exceeds `memory_limit` (bytes; default: the machine's
/// available memory).
pub fn solve_open_symmetric(
    mesh: &Mesh,
    rho: f64,
    reference_point: DVec3,
    edge: EdgeTreatment,
    symmetry: &CyclicSymmetry,
    memory_limit: Option<u64>,
) -> Result<OpenSolution, OpenShellError> {
    let report = validate_sheet(mesh, rho, reference_point)?;
    let n = mesh.len();
    let t_start = std::time::Instant::now();
    if symmetry.order >= 2 && n.is_multiple_of(symmetry.order) {
        let needed = memory_estimate_symmetric(n, symmetry.order);
        check_memory(
            &format!(
                "the block-circulant system ({} sectors of {} panels)",
                symmetry.order,
                n / symmetry.order
            ),
            needed,
            memory_limit,
        )?;
    }
    let treated = apply_edge_treatment(mesh, edge)?;
    let mesh = treated.as_ref().unwrap_or(mesh);
    let order = sector_ordering(mesh, symmetry)?;
    let big_n = symmetry.order;
    let m = order.sector_size;

    // Corners of every panel in sector-major order: index d * m + j is panel (d, j).
    let corners: Vec<([DVec3; 4], usize)> = order
        .sector
        .iter()
        .flatten()
        .map(|&p| mesh.panel_points(p))
        .collect();
    let (w, w1) = harmonic_roots(big_n);

    // C_0 = sum_d B_d (real) and C_1 = sum_d B_d w^d, assembled row by row from the first block
    // row without storing it.
    let mut c0 = vec![0.0f64; m * m];
    let mut c1 = vec![c64::new(0.0, 0.0); m * m];
    c0.par_chunks_mut(m)
        .zip(c1.par_chunks_mut(m))
        .enumerate()
        .for_each(|(i, (r0, r1))| {
            let p = &mesh.panels[order.sector[0][i]];
            let (c, nrm) = (p.centroid, p.normal);
            for (d, wd) in w.iter().enumerate() {
                for j in 0..m {
                    let (v, k) = &corners[d * m + j];
                    let b = nrm.dot(doublet_panel_velocity(c, &v[..*k]));
                    r0[j] += b;
                    r1[j] += *wd * b;
                }
            }
        });

    // Right-hand sides and their harmonics 0 and 1: b_k = (1/N) sum_g b_g w^(-k g).
    let normal_velocity: Vec<[f64; 6]> = mesh
        .panels
        .iter()
        .map(|p| generalised_normal(p.centroid, p.normal, reference_point))
        .collect();
    let inv_n = 1.0 / big_n as f64;
    let b0 = Mat::from_fn(m, 6, |i, k| {
        (0..big_n)
            .map(|g| normal_velocity[order.sector[g][i]][k])
            .sum::<f64>()
            * inv_n
    });
    let b1 = Mat::from_fn(m, 6, |i, k| {
        (0..big_n)
            .map(|g| w[g].conj() * normal_velocity[order.sector[g][i]][k])
            .sum::<c64>()
            * inv_n
    });
    // Guard: the RHS must be exactly its harmonics 0 and +-1.
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for k in 0..6 {
        for g in 0..big_n {
            for i in 0..m {
                let exact = normal_velocity[order.sector[g][i]][k];
                let back = b0[(i, k)] + w1 * (b1[(i, k)] * w[g]).re;
                worst = worst.max((exact - back).abs());
                scale = scale.max(exact.abs());
            }
        }
    }
    // Consistent with the normal tolerance of `sector_ordering` (1e-6 plus the position
    // tolerance over the smallest panel diameter).
    let dmin = mesh
        .panels
        .iter()
        .fold(f64::INFINITY, |a, p| a.min(p.diameter))
        .max(f64::MIN_POSITIVE);
    let tol_pos = symmetry.tolerance * mesh.bbox_diagonal();
    let allowed = (1e-5 + 40.0 * tol_pos / dmin) * scale.max(f64::MIN_POSITIVE);
    if worst > allowed {
        return Err(OpenShellError::Invalid(format!(
            "the rigid-body normal velocities are not carried by harmonics 0 and +-1 of the \
             {big_n}-fold symmetry (residual {worst:.3e}): the panel normals do not follow the \
             rotation"
        )));
    }

    let assembly_time_s = t_start.elapsed().as_secs_f64();
    let t_solve = std::time::Instant::now();
    let x0 = lu_solve(c0, m, &b0)?;
    let x1 = crate::solve::ComplexLu::factor(c1, m).solve(&b1)?;

    // x_g = X_0 + w1 Re(X_1 w^g).
    let mut doublet = vec![[0.0; 6]; n];
    for (g, row) in order.sector.iter().enumerate() {
        for (i, &p) in row.iter().enumerate() {
            doublet[p] = std::array::from_fn(|k| x0[(i, k)] + w1 * (x1[(i, k)] * w[g]).re);
        }
    }
    Ok(OpenSolution {
        added_mass: added_mass_of_sheet(mesh, rho, &doublet, &normal_velocity),
        reference_point,
        rho,
        doublet,
        normal_velocity,
        free_edges: report.free_edges,
        edge,
        assembly_time_s,
        solve_time_s: t_solve.elapsed().as_secs_f64(),
        memory_bytes: memory_estimate_symmetric(n, symmetry.order),
    })
}

/// A reflection plane of a mesh: the points `x` with `(x - point) . normal = 0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MirrorPlane {
    /// A point of the plane (the panels' area centroid), m.
    pub point: DVec3,
    /// Unit normal, its largest component positive.
    pub normal: DVec3,
}

/// Largest number of distinct candidate planes through a symmetry axis that
/// [`detect_mirrors`] verifies (bisectors of one panel and its look-alikes, see there).
pub const MIRROR_MAX_AXIS_CANDIDATES: usize = 4096;

/// Relative difference of two second-moment eigenvalues below which their plane is treated as
/// degenerate (a body of revolution, an `N >= 3`-fold symmetric mesh) by [`detect_mirrors`].
pub const MIRROR_DEGENERATE_EIGEN: f64 = 1e-2;

/// Area centroid and unit eigenvectors / eigenvalues of the panel second-moment tensor
/// `sum A (c - c0)(c - c0)^T`; `None` for an empty mesh, zero total area or non-finite data.
fn second_moments(mesh: &Mesh) -> Option<(DVec3, [f64; 3], [DVec3; 3])> {
    if mesh.is_empty() {
        return None;
    }
    let area: f64 = mesh.panels.iter().map(|p| p.area).sum();
    if !(area > 0.0 && area.is_finite()) {
        return None;
    }
    let c0 = mesh
        .panels
        .iter()
        .map(|p| p.centroid * p.area)
        .sum::<DVec3>()
        / area;
    if !c0.is_finite() {
        return None;
    }
    let mut j = [[0.0; 3]; 3];
    for p in &mesh.panels {
        let d = p.centroid - c0;
        for (r, row) in j.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v += p.area * d[r] * d[c];
            }
        }
    }
    if j.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let (l, e) = symmetric_eigen3(j);
    Some((c0, l, e))
}

/// The sign convention of a plane normal: unit length, largest-magnitude component positive.
fn canonical_normal(n: DVec3) -> DVec3 {
    let n = n.normalize_or_zero();
    let a = n.abs();
    let big = if a.x >= a.y && a.x >= a.z {
        n.x
    } else if a.y >= a.z {
        n.y
    } else {
        n.z
    };
    if big < 0.0 {
        -n
    } else {
        n
    }
}

/// Whether the reflection in the plane through `c0` with unit normal `nrm` maps every panel of
/// `mesh` onto a panel (centroid within `tol` found in `grid`, same corner count, area within
/// round-off plus what `tol` allows, every reflected corner within `tol` of one of its
/// corners) and no two panels onto the same one. `stamp` is scratch space of `mesh.len()`
/// entries, `id` a value not yet stored in it. Stops at the first panel that fails.
#[allow(clippy::too_many_arguments)] // the shared lookup structures of one detection
fn is_mirror(
    mesh: &Mesh,
    grid: &PointGrid,
    centroids: &[DVec3],
    tol: f64,
    c0: DVec3,
    nrm: DVec3,
    stamp: &mut [u32],
    id: u32,
) -> bool {
    let reflect = |v: DVec3| v - nrm * (2.0 * (v - c0).dot(nrm));
    for panel in &mesh.panels {
        let Some(q) = nearest(grid, tol, centroids, reflect(panel.centroid)) else {
            return false;
        };
        let other = &mesh.panels[q];
        if stamp[q] == id || other.n_nodes != panel.n_nodes {
            return false;
        }
        let d = panel.diameter.max(other.diameter);
        if (panel.area - other.area).abs() > 1e-6 * panel.area.max(other.area) + 4.0 * tol * d {
            return false;
        }
        let corners_ok = panel.node_slice().iter().all(|&a| {
            let ra = reflect(mesh.vertices[a]);
            other
                .node_slice()
                .iter()
                .any(|&b| mesh.vertices[b].distance(ra) <= tol)
        });
        if !corners_ok {
            return false;
        }
        stamp[q] = id;
    }
    true
}

/// Finds the reflection planes that map `mesh` onto itself.
///
/// A plane qualifies when the reflection in it carries every panel, as the set of its corner
/// positions, onto a panel of the mesh (one-to-one), within `tolerance` times the bounding-box
/// diagonal (a positive relative tolerance below `0.1`;
/// [`DETECT_TOLERANCE`](crate::problem::DETECT_TOLERANCE), `1e-5`, suits single-precision
/// STL). The orientation of the panels is not compared (a reflection reverses it; an open sheet
/// may be oriented either way).
///
/// Method. A reflection that maps the mesh onto itself preserves the panel areas, hence the
/// area centroid `c0` of the panels (which lies on the plane) and the second-moment tensor
/// `J = sum A (c - c0)(c - c0)^T` (whose eigenvector the plane's normal is). The candidates,
/// all through `c0`, have the normals:
/// 1. the three eigenvectors of `J` (enough when its eigenvalues are distinct, e.g. an
///    ellipsoid or a box with unequal sides);
/// 2. the coordinate axes (for meshes whose eigenvectors are ill-defined: a cube, a sphere);
/// 3. when two eigenvalues agree to [`MIRROR_DEGENERATE_EIGEN`] (a body of revolution, an
///    `N`-gore canopy, any `N >= 3`-fold symmetric mesh; all three for a sphere or a cube), the
///    planes containing the axis (the third eigenvector, and also each coordinate axis when all
///    three agree) that carry a reference panel `p` (the one farthest from the axis) onto a
///    panel `q` at the same axial position and radius: the plane through the axis and `p`'s
///    centroid, and the bisector of `p` and each such `q`. Any mirror plane containing the axis
///    is among them (it must carry `p` onto such a `q`). For an `N`-fold cyclic symmetry with
///    one mirror plane at angle `phi0` these are exactly the angles `phi0 + k pi / N` that the
///    symmetry allows (through the gore centre lines and the seams of a canopy: `N` planes),
///    found without knowing `N` and also when a panel centred on the axis keeps
///    [`sector_ordering`] from verifying the rotation. At most
///    [`MIRROR_MAX_AXIS_CANDIDATES`] distinct axis planes are tried per axis.
///
/// Each distinct candidate is verified by reflecting every panel's centroid and corners and
/// matching them through a hash grid ([`PointGrid`], cells of the tolerance): `O(n)` per
/// candidate, stopping at the first panel that fails (a wrong plane usually fails at once), so
/// the cost is `O(n)` for the scan plus `O(n)` per plane found. Returns every verified plane
/// once (normals canonical: largest component positive), in candidate order; the planes found
/// are those among the candidates, so for a mesh with many planes (an icosphere has 15) at
/// least the coordinate planes and the axis planes of the candidate axes are reported, not
/// necessarily all. Empty for an empty or degenerate mesh (no area, non-finite coordinates) or
/// an invalid tolerance; never panics.
///
/// The planes are reported by [`crate::problem::solve`] but not yet used to reduce the solve:
/// the block-circulant path uses the cyclic symmetry only.
pub fn detect_mirrors(mesh: &Mesh, tolerance: f64) -> Vec<MirrorPlane> {
    detect_mirrors_with(mesh, tolerance, None)
}

/// [`detect_mirrors`] on a mesh whose cyclic symmetry `cyclic` is already verified: a verified
/// mirror plane through its axis brings the other `N - 1` (the planes at multiples of `pi / N`
/// about the axis from it: the composition of a reflection and a rotation by `2 pi k / N` is the
/// reflection in the plane turned by `pi k / N`; the dihedral group, Armstrong, *Groups and
/// Symmetry*, 1988, ch. 5) without verifying them panel by panel, and a candidate parallel to a
/// plane already found is not verified again. Same planes, fewer checks.
pub fn detect_mirrors_with(
    mesh: &Mesh,
    tolerance: f64,
    cyclic: Option<&CyclicSymmetry>,
) -> Vec<MirrorPlane> {
    if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 0.1) {
        return Vec::new();
    }
    if mesh.vertices.iter().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    let Some((c0, l, e)) = second_moments(mesh) else {
        return Vec::new();
    };
    let diag = mesh.bbox_diagonal();
    let tol = tolerance * diag;
    if !(tol > 0.0 && tol.is_finite()) {
        return Vec::new();
    }
    let n = mesh.len();
    let centroids: Vec<DVec3> = mesh.panels.iter().map(|p| p.centroid).collect();
    let lmax = l
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let close = |a: f64, b: f64| (a - b).abs() <= MIRROR_DEGENERATE_EIGEN * lmax;

    let mut candidates: Vec<DVec3> = e.to_vec();
    candidates.extend([DVec3::X, DVec3::Y, DVec3::Z]);
    let mut axes: Vec<DVec3> = (0..3)
        .filter(|&k| close(l[(k + 1) % 3], l[(k + 2) % 3]))
        .map(|k| e[k])
        .collect();
    if axes.len() == 3 {
        axes.extend([DVec3::X, DVec3::Y, DVec3::Z]);
    }
    // Candidate planes through each axis: from a reference panel and its look-alikes.
    for axis in axes {
        let a = axis.normalize_or_zero();
        if a == DVec3::ZERO {
            continue;
        }
        let split = |c: DVec3| {
            let d = c - c0;
            let h = d.dot(a);
            (h, d - a * h)
        };
        let Some((ip, rp)) = centroids
            .iter()
            .enumerate()
            .map(|(i, &c)| (i, split(c).1.length()))
            .max_by(|x, y| x.1.total_cmp(&y.1))
        else {
            continue;
        };
        if rp <= 4.0 * tol {
            continue; // every centroid on the axis: nothing to bisect
        }
        let (hp, dp) = split(centroids[ip]);
        let area_p = mesh.panels[ip].area;
        let d_p = mesh.panels[ip].diameter;
        let mut found = 0usize;
        // The plane through the axis and p itself.
        candidates.push(a.cross(dp));
        for (q, &c) in centroids.iter().enumerate() {
            if found >= MIRROR_MAX_AXIS_CANDIDATES {
                break;
            }
            let (h, d) = split(c);
            let other = &mesh.panels[q];
            if q == ip
                || (h - hp).abs() > 4.0 * tol
                || (d.length() - rp).abs() > 4.0 * tol
                || other.n_nodes != mesh.panels[ip].n_nodes
                || (other.area - area_p).abs() > 1e-6 * area_p + 4.0 * tol * d_p
            {
                continue;
            }
            let chord = d - dp;
            if chord.length() <= 4.0 * tol {
                continue;
            }
            candidates.push(chord);
            found += 1;
        }
    }

    // Distinct candidate normals (up to sign), then verification.
    let grid = PointGrid::from_points(&centroids, tol);
    let mut stamp = vec![0u32; n];
    let mut tried: std::collections::HashSet<[i64; 3]> = std::collections::HashSet::new();
    let mut planes = Vec::new();
    for cand in candidates {
        let nrm = canonical_normal(cand);
        if !nrm.is_finite() || nrm == DVec3::ZERO {
            continue;
        }
        // Normals equal to 1e-7 (round-off of the same candidate) are tried once.
        let key = (nrm * 1e7).round();
        if !tried.insert([key.x as i64, key.y as i64, key.z as i64]) {
            continue;
        }
        // The same plane found from a slightly different candidate (round-off): once.
        let known = |planes: &[MirrorPlane], m: DVec3| {
            planes.iter().any(|p| p.normal.cross(m).length() < 1e-6)
        };
        if known(&planes, nrm) {
            continue;
        }
        let id = tried.len() as u32;
        if is_mirror(mesh, &grid, &centroids, tol, c0, nrm, &mut stamp, id) {
            planes.push(MirrorPlane {
                point: c0,
                normal: nrm,
            });
            // Its images under the cyclic symmetry, when the plane holds the axis.
            if let Some(cy) = cyclic {
                let u = cy.axis.normalize_or_zero();
                let on_axis = (c0 - cy.origin).cross(u).length() <= 4.0 * tol;
                if cy.order >= 2 && u != DVec3::ZERO && nrm.dot(u).abs() < 1e-9 && on_axis {
                    for k in 1..cy.order {
                        let m = canonical_normal(rotate(nrm, u, PI * k as f64 / cy.order as f64));
                        if !known(&planes, m) {
                            planes.push(MirrorPlane {
                                point: c0,
                                normal: m,
                            });
                        }
                    }
                }
            }
        }
    }
    planes
}
