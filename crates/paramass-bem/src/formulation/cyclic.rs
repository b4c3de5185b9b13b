//! The corrected direct method ([`super::Formulation::Direct`] with both corrections) on a
//! closed mesh with an `N`-fold cyclic symmetry, in the harmonics of the rotation.
//!
//! # Method
//! Let `sigma` be the rotation by `2 pi / N` about the axis and order the panels by
//! [`sector_ordering`]: `sector[g][i] = sigma^g r_i`, `r_i` the representative of orbit `i`
//! (`m = n / N` orbits, all of size `N`; a panel centred on the axis is refused). With
//! collocation at the centroids, the kernels `G = -1/(4 pi r)` and `dG/dn_y` and the panel
//! quadratures are invariant under a common rotation of the point and the panel, so the matrix
//! of `direct_row` (its free term `1 - sum D_ij` included) commutes with the panel
//! permutation: `A(sigma^g r_i, sigma^h r_j) = B_(h-g)(i, j)`, `B_d(i, j) = A(r_i, sigma^d r_j)`,
//! block-circulant (Davis, *Circulant Matrices*, 2nd ed., 1994, sec. 5.6). Only the `m` rows of
//! the representatives are computed (`n` entries each: `n^2 / N` kernel evaluations).
//!
//! About a point `o` on the axis the mode data of the image panels follow from the
//! representatives': the generalised normal `g = (n, (x - o) x n)` satisfies
//! `g(sigma^t x) = Q_t g(x)`, `Q_t = diag(R_t, R_t)`, `R_t` the rotation by `2 pi t / N`; the
//! right-hand side `sum_j S_ij g_j` (`S` invariant too) and the defect of the correction
//! ([`defect`]: built from the potential, which transforms the same way, and from
//! `a_j = n_j x e`, which does too) inherit it \[derived\]. So they are computed at the
//! representatives only and carried to the images by `Q_t`. The components of `Q_t v` are
//! `P v + cos(2 pi t / N) (I - P) v + sin(2 pi t / N) u x v` on each half (`P` the projection on
//! the axis `u`): only the harmonics `0` and `+-1` of the orbit index appear.
//!
//! With `w = exp(2 pi i / N)`, `b_k(i) = (1 / N) sum_g w^(-k g) b(sigma^g r_i)` and
//! `C_k = sum_d B_d w^(k d)`, the `n`-unknown system `A x = b` splits into
//! `C_0 X_0 = b_0` (real) and `C_1 X_1 = b_1` (complex), and
//! `x(sigma^g r_i) = X_0(i) + w_1 Re(w^g X_1(i))`, `w_1 = 2` (`1` for `N = 2`, where harmonic 1
//! is real and its own conjugate) [derived: `A` applied to `X_k(j) w^(k h)` gives
//! `w^(k g) (C_k X_k)(i)`; harmonic `-1` is the conjugate of `+1` for real data]. Both `C_0` and
//! `C_1` are diagonal blocks of the Fourier transform of `A`, non-singular when `A` is. The two
//! factorisations are kept and solve the defect correction too.
//!
//! The potentials are then moved to the reference point (exact, [`transfer_modes`]: the defect
//! and its correction are linear in the modes and their constant part lives in the rotations,
//! which the move keeps) and finished on the whole mesh like the dense solve
//! (`finish_direct`: the integration over the smooth surface of [`defect`], `O(n)` per-panel
//! stencils). The result equals
//! [`super::solve_closed`] on the same mesh up to round-off and the symmetry tolerance of the
//! mesh (the tests check the matrix entries to `1e-8` of the largest and the added mass to
//! `1e-9`).
//!
//! Cost: `O(n^2 / N)` kernel evaluations for the matrix and for the defect, `O(m^3)` flops for
//! the factorisations, `O(m^2 + n)` memory
//! ([`crate::symmetry::memory_estimate_symmetric`]).

use std::sync::atomic::AtomicUsize;
use std::time::Instant;

use faer::{c64, Mat};
use glam::DVec3;
use rayon::prelude::*;

use super::{
    defect, direct_row, finish_direct, generalized_normals, report_progress, BemError, Formulation,
    Options, Solution,
};
use crate::added_mass::transfer_modes;
use crate::kernel::{FarTable, KPanel};
use crate::mesh::Mesh;
use crate::solve::{self, ComplexLu, DenseLu, SolveError, SolverUsed};
use crate::symmetry::{
    harmonic_roots, memory_estimate_symmetric, rotation_columns, sector_ordering, CyclicSymmetry,
    SectorOrdering,
};

/// The harmonics 0 and 1 of the orbits of a [`SectorOrdering`].
struct Harmonics<'a> {
    ord: &'a SectorOrdering,
    /// `w^g`, `g = 0 .. N - 1`.
    w: Vec<c64>,
    /// Weight of harmonic 1 in the reconstruction (2, or 1 for `N = 2`).
    w1: f64,
    /// The columns of `R_g` (images of the unit vectors).
    r: Vec<[DVec3; 3]>,
}

impl<'a> Harmonics<'a> {
    fn new(ord: &'a SectorOrdering) -> Self {
        let big_n = ord.symmetry.order;
        let (w, w1) = harmonic_roots(big_n);
        Harmonics {
            ord,
            w,
            w1,
            r: rotation_columns(ord.symmetry.axis, big_n),
        }
    }

    /// `Q_g v`, `Q_g = diag(R_g, R_g)`.
    fn q(&self, g: usize, v: &[f64; 6]) -> [f64; 6] {
        let c = &self.r[g];
        let t = c[0] * v[0] + c[1] * v[1] + c[2] * v[2];
        let o = c[0] * v[3] + c[1] * v[4] + c[2] * v[5];
        [t.x, t.y, t.z, o.x, o.y, o.z]
    }

    /// `b_0`, `b_1` of the data `b(sigma^g r_i) = Q_g v_i` (module docs), `v_i` given at the
    /// representatives.
    fn project(&self, v: &[[f64; 6]]) -> (Mat<f64>, Mat<c64>) {
        let big_n = self.w.len();
        let inv_n = 1.0 / big_n as f64;
        let m = v.len();
        let mut b0 = Mat::<f64>::zeros(m, 6);
        let mut b1 = Mat::<c64>::zeros(m, 6);
        for (i, vi) in v.iter().enumerate() {
            for g in 0..big_n {
                let qv = self.q(g, vi);
                let wc = self.w[g].conj();
                for k in 0..6 {
                    b0[(i, k)] += qv[k] * inv_n;
                    b1[(i, k)] += wc * (qv[k] * inv_n);
                }
            }
        }
        (b0, b1)
    }

    /// The whole-mesh values `x(sigma^g r_i) = X_0(i) + w_1 Re(w^g X_1(i))`.
    fn expand(&self, x0: &Mat<f64>, x1: &Mat<c64>) -> Vec<[f64; 6]> {
        let n = self.ord.sector.len() * self.ord.sector_size;
        let mut out = vec![[0.0; 6]; n];
        for (g, row) in self.ord.sector.iter().enumerate() {
            for (i, &p) in row.iter().enumerate() {
                out[p] =
                    std::array::from_fn(|k| x0[(i, k)] + self.w1 * (x1[(i, k)] * self.w[g]).re);
            }
        }
        out
    }
}

/// The two factorised harmonic systems.
struct Factors {
    c0: DenseLu,
    c1: ComplexLu,
}

impl Factors {
    /// The solution on the whole mesh for the data `v` at the representatives (carried to the
    /// images by `Q_g`).
    fn solve(&self, h: &Harmonics, v: &[[f64; 6]]) -> Result<Vec<[f64; 6]>, SolveError> {
        let (b0, b1) = h.project(v);
        let x0 = self.c0.solve(&b0)?;
        let x1 = self.c1.solve(&b1)?;
        Ok(h.expand(&x0, &x1))
    }
}

/// The rows of the direct system at the representatives of a cyclic symmetry, for inspection
/// and tests ([`representative_rows`]).
#[derive(Debug, Clone)]
pub struct RepresentativeRows {
    /// The verified panel ordering: `ordering.sector[0][i]` is the panel of row `i`.
    pub ordering: SectorOrdering,
    /// Row `i` of the dense matrix ([`super::direct_system`]), `n` entries in the mesh's panel
    /// order.
    pub rows: Vec<Vec<f64>>,
    /// The right-hand sides of the six modes at the representatives, about the symmetry's
    /// axis point `ordering.symmetry.origin`.
    pub rhs: Vec<[f64; 6]>,
}

/// The panel ordering of `sym` on `mesh`, with the errors of the closed-body path.
fn ordering(mesh: &Mesh, sym: &CyclicSymmetry) -> Result<SectorOrdering, BemError> {
    sector_ordering(mesh, sym).map_err(|e| match e {
        crate::open_shell::OpenShellError::Invalid(s) => BemError::Invalid(s),
        other => other.into(),
    })
}

/// The rows of the direct system (`direct_row`) at the representatives of the orbits
/// of `sym` (the first sector of [`sector_ordering`]), with their right-hand sides about the
/// axis point: what [`solve_closed_cyclic`] assembles. The row of the image panel
/// `sigma^g r_i` is row `i` permuted (`A(sigma^g r_i, sigma^g j) = A(r_i, j)`) and its
/// right-hand side is `Q_g` times row `i`'s (module docs).
///
/// # Errors
/// [`BemError::Mesh`] for an invalid closed mesh, [`BemError::Invalid`] when the mesh does not
/// have the symmetry.
pub fn representative_rows(
    mesh: &Mesh,
    opts: &Options,
    sym: &CyclicSymmetry,
) -> Result<RepresentativeRows, BemError> {
    mesh.validate_closed()?;
    let ord = ordering(mesh, sym)?;
    let kp = KPanel::all(mesh);
    let table = FarTable::new(&kp, &opts.far_field);
    let normals = generalized_normals(mesh, sym.origin);
    let nm: [Vec<f64>; 6] = std::array::from_fn(|m| normals.iter().map(|v| v[m]).collect());
    let n = mesh.len();
    let (rows, rhs): (Vec<Vec<f64>>, Vec<[f64; 6]>) = ord.sector[0]
        .par_iter()
        .map(|&p| {
            let mut row = vec![0.0; n];
            let b = direct_row(p, &kp, &table, &nm, &opts.far_field, &mut row);
            (row, b)
        })
        .unzip();
    Ok(RepresentativeRows {
        ordering: ord,
        rows,
        rhs,
    })
}

/// [`harmonics_pay_off`] takes the harmonics while `n / N <= HARMONIC_GAIN_FACTOR * N^2`.
pub const HARMONIC_GAIN_FACTOR: usize = 250;

/// Whether [`solve_closed_cyclic`] is expected to be faster than the dense
/// [`super::solve_closed`] (with [`crate::SolverChoice::Auto`]) for `n` panels in `order`
/// sectors: `m = n / order <= HARMONIC_GAIN_FACTOR * order^2`.
///
/// Cost model: the harmonic path spends `K n^2 / N` on its rows and defect sweeps and about
/// `c m^3` on its two LU factorisations (`10/3 m^3` flops: a real and a complex one), the dense
/// path `D n^2` (rows, defect sweeps and GMRES, which converges in a few iterations), so the
/// harmonics win while `m <= (D N^2 - K N) / c`. Measured on this project's 2-core machine
/// (2026-12-16, `problem::solve` defaults, icosahedral spheres with their 2-fold symmetry and
/// latitude-longitude spheroids): `D` about `5e-8 s`, `K` about `3e-8 s`, `c` about
/// `1.2e-10 s`, i.e. `m <= 420 N^2 - 250 N`; with `N = 2` the two paths took 0.056 s against
/// 0.093 s at `m = 490`, 0.21-0.23 s against 0.22-0.29 s at `m = 900-1000`, and 1.0 s against
/// 0.71 s at `m = 1960`. The bound is rounded down to `250 N^2` (`m <= 1000` for `N = 2`, 2250
/// for `N = 3`; a latitude-longitude mesh with `N` in the tens takes the harmonics at any size
/// that fits in memory).
pub fn harmonics_pay_off(n: usize, order: usize) -> bool {
    order >= 2 && n / order <= HARMONIC_GAIN_FACTOR.saturating_mul(order.saturating_mul(order))
}

/// Estimated peak memory (bytes) of [`solve_closed_cyclic`] for `n` panels in `order`
/// sectors: that of the block-circulant open-sheet solver
/// ([`memory_estimate_symmetric`]: the real `C_0`, the complex `C_1` and their factor copies,
/// plus 1 KiB per panel), plus one assembly row of `n` entries per worker thread.
pub fn memory_estimate_cyclic(n: usize, order: usize) -> u64 {
    let threads = rayon::current_num_threads() as u64;
    memory_estimate_symmetric(n, order)
        .saturating_add(8u64.saturating_mul(n as u64).saturating_mul(threads))
}

/// Solves the six radiation problems of a closed body with the cyclic symmetry `sym` by the
/// corrected direct method in harmonics (module docs): the same [`Solution`] as
/// [`super::solve_closed`] with the direct formulation (potentials, normal velocities and
/// matrix about `opts.reference_point`, the corrections when `opts.corrections`), in the
/// mesh's panel order. `opts.solver` and `opts.gmres` are not used: the two reduced systems
/// are factorised by LU ([`Solution::solver`] is [`SolverUsed::Lu`]).
///
/// # Errors
/// [`BemError::Invalid`] for a bad density or reference point, the source formulation, or a
/// mesh without the symmetry (every panel must rotate onto a panel, none onto itself);
/// [`BemError::Mesh`] for an invalid closed mesh; [`BemError::Solve`] when the estimate
/// [`memory_estimate_cyclic`] exceeds `opts.memory_limit` (or the machine's budget) or a
/// reduced system is singular.
pub fn solve_closed_cyclic(
    mesh: &Mesh,
    opts: &Options,
    sym: &CyclicSymmetry,
) -> Result<Solution, BemError> {
    super::check_density_and_point(opts)?;
    if opts.formulation != Formulation::Direct {
        return Err(BemError::Invalid(
            "the block-circulant closed-body solver is for the direct formulation only".into(),
        ));
    }
    mesh.validate_closed()?;
    let n = mesh.len();
    let ord = ordering(mesh, sym)?;
    let big_n = sym.order;
    let m = ord.sector_size;
    let need = memory_estimate_cyclic(n, big_n);
    solve::check_memory(
        &format!("the block-circulant direct system ({big_n} sectors of {m} panels)"),
        need,
        opts.memory_limit,
    )?;
    let h = Harmonics::new(&ord);
    let origin = sym.origin;
    let normals = generalized_normals(mesh, origin);
    // The images' mode data must be `Q_g` times the representatives' (implied by the
    // verification of `sector_ordering`: centroids within `tol`, normals within
    // `e_n = 1e-6 + 4 tol / d`, so the moments `(x - o) x n` within `e_n L + tol`, `L` the
    // largest distance from the origin; checked again, with twice those allowances).
    let tol = sym.tolerance * mesh.bbox_diagonal();
    let dmin = mesh
        .panels
        .iter()
        .fold(f64::INFINITY, |a, p| a.min(p.diameter))
        .max(f64::MIN_POSITIVE);
    let lever = mesh
        .panels
        .iter()
        .fold(0.0f64, |a, p| a.max((p.centroid - origin).length()));
    let e_n = 1e-6 + 4.0 * tol / dmin;
    let allowed = [2.0 * e_n, 2.0 * (e_n * lever + tol)];
    for (g, row) in ord.sector.iter().enumerate() {
        for (i, &p) in row.iter().enumerate() {
            let q = h.q(g, &normals[ord.sector[0][i]]);
            for k in 0..6 {
                let dev = (q[k] - normals[p][k]).abs();
                if dev.is_nan() || dev > allowed[k / 3] {
                    return Err(BemError::Invalid(format!(
                        "the mesh is not {big_n}-fold symmetric: the generalised normal of \
                         panel {p} is not the rotated one of panel {} (deviation {dev:.3e})",
                        ord.sector[0][i]
                    )));
                }
            }
        }
    }

    // C_0 = sum_d B_d and C_1 = sum_d w^d B_d from the representatives' rows.
    let t0 = Instant::now();
    let kp = KPanel::all(mesh);
    let ff = opts.far_field;
    let table = FarTable::new(&kp, &ff);
    let nm: [Vec<f64>; 6] = std::array::from_fn(|k| normals.iter().map(|v| v[k]).collect());
    let mut place = vec![(0usize, 0usize); n];
    for (d, row) in ord.sector.iter().enumerate() {
        for (j, &p) in row.iter().enumerate() {
            place[p] = (d, j);
        }
    }
    let done = AtomicUsize::new(0);
    let mut c0 = vec![0.0f64; m * m];
    let mut c1 = vec![c64::new(0.0, 0.0); m * m];
    let mut rhs = vec![[0.0; 6]; m];
    c0.par_chunks_mut(m)
        .zip(c1.par_chunks_mut(m))
        .zip(rhs.par_iter_mut())
        .enumerate()
        .for_each_init(
            || vec![0.0; n],
            |row, (i, ((r0, r1), b))| {
                *b = direct_row(ord.sector[0][i], &kp, &table, &nm, &ff, row);
                for (&v, &(d, j)) in row.iter().zip(&place) {
                    r0[j] += v;
                    r1[j] += h.w[d] * v;
                }
                report_progress(opts.progress, &done, m);
            },
        );
    drop(table);
    drop(kp);
    let assembly_time_s = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let f = Factors {
        c0: DenseLu::factor(c0, m),
        c1: ComplexLu::factor(c1, m),
    };
    let mut phi = f.solve(&h, &rhs)?;
    // The defect at the representatives, its correction with the same factorisations.
    let mut correction = if opts.corrections {
        let r = defect::defect_rows(mesh, &phi, &ord.sector[0], origin, &opts.far_field);
        let neg: Vec<[f64; 6]> = r.iter().map(|v| v.map(|x| -x)).collect();
        Some(f.solve(&h, &neg)?)
    } else {
        None
    };
    // About the reference point (exact), then finished on the whole mesh as the dense solve.
    let r = opts.reference_point - origin;
    transfer_modes(&mut phi, r);
    if let Some(c) = &mut correction {
        transfer_modes(c, r);
    }
    let normals = generalized_normals(mesh, opts.reference_point);
    let (added_mass, potential, corrections) = finish_direct(
        mesh,
        &normals,
        phi,
        correction.as_deref(),
        opts.rho,
        opts.reference_point,
    );
    Ok(Solution {
        added_mass,
        reference_point: opts.reference_point,
        rho: opts.rho,
        formulation: Formulation::Direct,
        solver: SolverUsed::Lu,
        iterations: 0,
        potential,
        normal_velocity: normals,
        source_strength: None,
        assembly_time_s,
        solve_time_s: t1.elapsed().as_secs_f64(),
        memory_bytes: need,
        corrections,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::{box_mesh, sphere_latlong};

    #[test]
    fn a_wrong_symmetry_is_an_error_not_a_panic() {
        let mesh = sphere_latlong(1.0, 6, 12).unwrap();
        let o = Options::default();
        // 5 does not divide 72; 8 divides it but is not a symmetry; the x axis is none either.
        for sym in [
            CyclicSymmetry {
                order: 5,
                origin: DVec3::ZERO,
                axis: DVec3::Z,
                tolerance: 1e-7,
            },
            CyclicSymmetry {
                order: 8,
                origin: DVec3::ZERO,
                axis: DVec3::Z,
                tolerance: 1e-7,
            },
            CyclicSymmetry {
                order: 12,
                origin: DVec3::ZERO,
                axis: DVec3::X,
                tolerance: 1e-7,
            },
            CyclicSymmetry {
                order: 12,
                origin: DVec3::new(0.1, 0.0, 0.0),
                axis: DVec3::Z,
                tolerance: 1e-7,
            },
        ] {
            assert!(
                matches!(
                    solve_closed_cyclic(&mesh, &o, &sym),
                    Err(BemError::Invalid(_))
                ),
                "{sym:?}"
            );
        }
        // A box has panels centred on its axes: refused, not mis-solved.
        let b = box_mesh(DVec3::new(1.0, 1.0, 2.0), 2).unwrap();
        let s = CyclicSymmetry {
            order: 4,
            origin: DVec3::ZERO,
            axis: DVec3::Z,
            tolerance: 1e-7,
        };
        assert!(matches!(
            solve_closed_cyclic(&b, &o, &s),
            Err(BemError::Invalid(_))
        ));
        let src = Options {
            formulation: Formulation::Source,
            ..Default::default()
        };
        let z = CyclicSymmetry {
            order: 12,
            origin: DVec3::ZERO,
            axis: DVec3::Z,
            tolerance: 1e-7,
        };
        assert!(matches!(
            solve_closed_cyclic(&mesh, &src, &z),
            Err(BemError::Invalid(_))
        ));
        assert!(solve_closed_cyclic(&mesh, &o, &z).is_ok());
    }

    #[test]
    fn small_sphere_equals_the_dense_solve() {
        // 12 sectors of 6 panels, reference point off the axis, N = 2 as well (a sub-symmetry).
        let mesh = sphere_latlong(1.0, 6, 12).unwrap();
        let o = Options {
            reference_point: DVec3::new(0.3, -0.2, 0.5),
            solver: crate::SolverChoice::Lu,
            ..Default::default()
        };
        let dense = super::super::solve_closed(&mesh, &o).unwrap();
        let big = dense
            .added_mass
            .m
            .iter()
            .flatten()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        for order in [12, 6, 2] {
            let sym = CyclicSymmetry {
                order,
                origin: DVec3::ZERO,
                axis: DVec3::Z,
                tolerance: 1e-7,
            };
            let c = solve_closed_cyclic(&mesh, &o, &sym).unwrap();
            let d = c.added_mass.max_abs_diff(&dense.added_mass);
            assert!(d < 1e-11 * big, "N = {order}: {d:e}");
            for (a, b) in c.potential.iter().zip(&dense.potential) {
                for k in 0..6 {
                    assert!((a[k] - b[k]).abs() < 1e-11, "N = {order}");
                }
            }
        }
    }
}
