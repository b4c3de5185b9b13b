//! Dense linear solvers for the boundary-element systems: LU (faer) and restarted GMRES, a
//! memory estimate and a refusal when it will not fit.
//!
//! Matrices are stored row-major in a `Vec<f64>` of length `n * n` (rows are assembled in
//! parallel, one contiguous chunk each) and viewed by faer as `MatRef::from_row_major_slice`.
//! All six right-hand sides are solved at once.

mod memory;

pub use memory::{
    check_memory, memory_budget, parse_cgroup_limit, parse_limits_address_space, parse_meminfo,
    parse_vm_size, MemoryBudget, DEFAULT_MEMORY_BUDGET,
};

use faer::prelude::*;
use faer::{c64, Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Which dense solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverChoice {
    /// LU up to [`AUTO_LU_MAX_PANELS`] unknowns, GMRES beyond.
    Auto,
    /// Dense LU with partial pivoting (faer): `2/3 n^3` flops, `2 * 8 n^2` bytes.
    Lu,
    /// Restarted GMRES with a Jacobi preconditioner: `O(n^2)` per iteration, `8 n^2` bytes.
    Gmres,
}

/// The solver that was actually used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverUsed {
    /// Dense LU.
    Lu,
    /// GMRES.
    Gmres,
}

/// Above this many unknowns `Auto` uses GMRES: the second-kind systems of the closed-body
/// formulations converge in a few tens of iterations, whose `O(n^2)` cost beats LU's
/// `O(n^3)` from a few thousand unknowns on (see BENCHMARKS.md).
pub const AUTO_LU_MAX_PANELS: usize = 1500;

impl SolverChoice {
    /// The solver used for `n` unknowns.
    pub fn resolve(self, n: usize) -> SolverUsed {
        match self {
            SolverChoice::Lu => SolverUsed::Lu,
            SolverChoice::Gmres => SolverUsed::Gmres,
            SolverChoice::Auto => {
                if n <= AUTO_LU_MAX_PANELS {
                    SolverUsed::Lu
                } else {
                    SolverUsed::Gmres
                }
            }
        }
    }
}

/// GMRES settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmresOptions {
    /// Stop when `|b - A x| <= tol |b|` for every right-hand side.
    pub tol: f64,
    /// Krylov dimension before a restart.
    pub restart: usize,
    /// Total iteration limit.
    pub max_iter: usize,
}

impl Default for GmresOptions {
    fn default() -> Self {
        GmresOptions {
            tol: 1e-9,
            restart: 60,
            max_iter: 600,
        }
    }
}

/// Solver errors.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SolveError {
    /// The work will not fit in memory.
    #[error("{what} needs about {needed_mib:.0} MiB but only {available_mib:.0} MiB are available ({budget}); use fewer panels")]
    OutOfMemory {
        /// What was planned (e.g. "the 4000 x 4000 dense system").
        what: String,
        /// Estimated need, MiB.
        needed_mib: f64,
        /// Available, MiB.
        available_mib: f64,
        /// Where the limit comes from.
        budget: String,
    },
    /// GMRES did not reach the tolerance.
    #[error("GMRES did not converge: relative residual {residual:.3e} after {iterations} iterations (tolerance {tol:.1e})")]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// Worst relative residual.
        residual: f64,
        /// Requested tolerance.
        tol: f64,
    },
    /// The LU factorisation produced non-finite values (singular matrix).
    #[error("the system matrix is singular or ill-conditioned (non-finite solution)")]
    Singular,
}

/// Estimated peak memory (bytes) of assembling and solving an `n`-unknown dense system with
/// `nrhs` right-hand sides: the row-major matrix (`8 n^2`), plus for LU the factor copy made by
/// faer (`8 n^2`), plus for GMRES the Krylov bases (`8 n nrhs (restart + 2)`), plus per-panel data
/// (about 1 KiB per unknown).
pub fn memory_estimate(n: usize, nrhs: usize, solver: SolverUsed, gmres: &GmresOptions) -> u64 {
    let n = n as u64;
    let mat = 8u64.saturating_mul(n).saturating_mul(n);
    let extra = match solver {
        SolverUsed::Lu => mat,
        SolverUsed::Gmres => 8u64
            .saturating_mul(n)
            .saturating_mul(nrhs as u64)
            .saturating_mul(gmres.restart as u64 + 3),
    };
    mat.saturating_add(extra)
        .saturating_add(1024u64.saturating_mul(n))
}

/// Solves `A X = B` by LU with partial pivoting (faer), `A` row-major `n x n`, `B` `n x k`.
/// Consumes the matrix (freed before the solve returns).
pub fn lu_solve(a: Vec<f64>, n: usize, b: &Mat<f64>) -> Result<Mat<f64>, SolveError> {
    DenseLu::factor(a, n).solve(b)
}

/// Solves `A X = B` for a symmetric positive definite row-major `n x n` matrix `a` by the
/// Cholesky factorisation `A = L L^T` (faer; `n^3 / 3` flops, half of LU's). Only the lower
/// triangle is read. When the factorisation breaks down (the matrix is not numerically positive
/// definite) it falls back to [`lu_solve`] on the same matrix.
///
/// # Errors
/// [`SolveError::Singular`] for a non-finite solution.
pub fn spd_solve(a: Vec<f64>, n: usize, b: &Mat<f64>) -> Result<Mat<f64>, SolveError> {
    let llt = MatRef::from_row_major_slice(&a, n, n).llt(faer::Side::Lower);
    match llt {
        Ok(f) => {
            drop(a);
            let x = f.solve(b);
            if (0..x.ncols()).any(|j| x.col_as_slice(j).iter().any(|v| !v.is_finite())) {
                return Err(SolveError::Singular);
            }
            Ok(x)
        }
        Err(_) => lu_solve(a, n, b),
    }
}

/// A dense LU factorisation with partial pivoting (faer), kept for several right-hand sides.
pub struct DenseLu(faer::linalg::solvers::PartialPivLu<f64>);

impl DenseLu {
    /// Factorises the row-major `n x n` matrix `a` (consumed; freed before this returns).
    pub fn factor(a: Vec<f64>, n: usize) -> DenseLu {
        DenseLu(MatRef::from_row_major_slice(&a, n, n).partial_piv_lu())
    }

    /// Solves `A X = B`; a non-finite solution is [`SolveError::Singular`].
    pub fn solve(&self, b: &Mat<f64>) -> Result<Mat<f64>, SolveError> {
        let x = self.0.solve(b);
        for j in 0..x.ncols() {
            if x.col_as_slice(j).iter().any(|v| !v.is_finite()) {
                return Err(SolveError::Singular);
            }
        }
        Ok(x)
    }
}

/// A dense complex LU factorisation with partial pivoting (faer), kept for several
/// right-hand sides: the harmonic-1 systems of the block-circulant solvers.
pub struct ComplexLu(faer::linalg::solvers::PartialPivLu<c64>);

impl ComplexLu {
    /// Factorises the row-major `n x n` complex matrix `a` (consumed; freed before this
    /// returns).
    pub fn factor(a: Vec<c64>, n: usize) -> ComplexLu {
        ComplexLu(MatRef::from_row_major_slice(&a, n, n).partial_piv_lu())
    }

    /// Solves `A X = B`; a non-finite solution is [`SolveError::Singular`].
    pub fn solve(&self, b: &Mat<c64>) -> Result<Mat<c64>, SolveError> {
        let x = self.0.solve(b);
        for j in 0..x.ncols() {
            if x.col_as_slice(j)
                .iter()
                .any(|v| !(v.re.is_finite() && v.im.is_finite()))
            {
                return Err(SolveError::Singular);
            }
        }
        Ok(x)
    }
}

/// Outcome of [`gmres`].
#[derive(Debug, Clone)]
pub struct GmresResult {
    /// Solution, `n x k`.
    pub x: Mat<f64>,
    /// Iterations (matrix-block products).
    pub iterations: usize,
    /// Final relative residual of each column: the Givens-recurrence estimate when the last
    /// cycle converged (it equals the true residual in exact arithmetic; the tests compare the
    /// solution against LU), else the true residual recomputed at the last restart.
    pub residuals: Vec<f64>,
}

/// `y = A x` for a row-major `A` and a block `x` (`n x k`, `k <= 8`), in parallel over rows:
/// each row of `A` is streamed once for all `k` columns (the product is memory-bound).
pub fn matvec(a: &[f64], n: usize, x: MatRef<'_, f64>, y: &mut Mat<f64>) {
    let k = x.ncols();
    if k > 8 {
        let am = MatRef::from_row_major_slice(a, n, n);
        faer::linalg::matmul::matmul(y.as_mut(), Accum::Replace, am, x, 1.0, Par::rayon(0));
        return;
    }
    // Interleave x as [j][m] so the inner loop reads one cache line per row element.
    let mut xi = vec![[0.0f64; 8]; n];
    for (j, v) in xi.iter_mut().enumerate() {
        for m in 0..k {
            v[m] = x[(j, m)];
        }
    }
    let rows: Vec<[f64; 8]> = a
        .par_chunks(n.max(1))
        .map(|row| row_times_block(row, &xi))
        .collect();
    for (i, r) in rows.iter().enumerate() {
        for m in 0..k {
            y[(i, m)] = r[m];
        }
    }
}

/// `sum_j a_j x_j` for one matrix row and an interleaved block, compiled for AVX2+FMA when the
/// CPU has it (run-time dispatch).
fn row_times_block(row: &[f64], xi: &[[f64; 8]]) -> [f64; 8] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports the features enabled on `row_times_block_avx2`.
            return unsafe { row_times_block_avx2(row, xi) };
        }
    }
    row_times_block_body(row, xi)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn row_times_block_avx2(row: &[f64], xi: &[[f64; 8]]) -> [f64; 8] {
    row_times_block_body(row, xi)
}

#[inline(always)]
fn row_times_block_body(row: &[f64], xi: &[[f64; 8]]) -> [f64; 8] {
    let mut acc = [0.0f64; 8];
    for (aij, xj) in row.iter().zip(xi) {
        for m in 0..8 {
            acc[m] += aij * xj[m];
        }
    }
    acc
}

/// Restarted GMRES(m) (Saad & Schultz 1986) with right Jacobi preconditioning
/// (`A M^-1 y = b`, `x = M^-1 y`, `M = diag(A)`), run for all `k` right-hand sides together
/// so that each iteration is one matrix-block product (the matrix is read once for all six
/// modes). Modified Gram-Schmidt, Givens rotations, true-residual check at each restart.
/// Columns with `b = 0` return `x = 0`.
pub fn gmres(
    a: &[f64],
    n: usize,
    b: &Mat<f64>,
    opts: &GmresOptions,
) -> Result<GmresResult, SolveError> {
    let k = b.ncols();
    let m = opts.restart.max(1).min(n.max(1));
    let diag: Vec<f64> = (0..n)
        .map(|i| {
            let d = a[i * n + i];
            if d != 0.0 && d.is_finite() {
                1.0 / d
            } else {
                1.0
            }
        })
        .collect();
    let bnorm: Vec<f64> = (0..k).map(|c| norm(b.col_as_slice(c))).collect();
    let mut x = Mat::<f64>::zeros(n, k);
    let mut iterations = 0;
    let mut work = Mat::<f64>::zeros(n, k);
    let mut prod = Mat::<f64>::zeros(n, k);
    let mut resid = vec![0.0; k];
    let mut x_is_zero = true;
    loop {
        // True residual r = b - A x (b itself while x = 0).
        if x_is_zero {
            prod.as_mut().fill(0.0);
        } else {
            matvec(a, n, x.as_ref(), &mut prod);
        }
        x_is_zero = false;
        let mut active = vec![false; k];
        let mut basis: Vec<Vec<Vec<f64>>> = vec![Vec::new(); k];
        let mut beta = vec![0.0; k];
        for c in 0..k {
            let r: Vec<f64> = b
                .col_as_slice(c)
                .iter()
                .zip(prod.col_as_slice(c))
                .map(|(bi, pi)| bi - pi)
                .collect();
            let rn = norm(&r);
            resid[c] = if bnorm[c] > 0.0 { rn / bnorm[c] } else { 0.0 };
            if bnorm[c] > 0.0 && resid[c] > opts.tol {
                active[c] = true;
                beta[c] = rn;
                basis[c].push(r.iter().map(|v| v / rn).collect());
            }
        }
        if !active.iter().any(|&a| a) {
            return Ok(GmresResult {
                x,
                iterations,
                residuals: resid,
            });
        }
        if iterations >= opts.max_iter {
            let worst = resid.iter().fold(0.0_f64, |a, &r| a.max(r));
            return Err(SolveError::NotConverged {
                iterations,
                residual: worst,
                tol: opts.tol,
            });
        }
        // Arnoldi per column.
        let mut h: Vec<Vec<Vec<f64>>> = vec![Vec::new(); k]; // h[c][j] = column j (len j+2)
        let mut cs: Vec<Vec<(f64, f64)>> = vec![Vec::new(); k];
        let mut g: Vec<Vec<f64>> = (0..k).map(|c| vec![beta[c]]).collect();
        let mut running = active.clone();
        let mut est_c = vec![f64::INFINITY; k];
        for j in 0..m {
            if !running.iter().any(|&r| r) || iterations >= opts.max_iter {
                break;
            }
            for c in 0..k {
                let dst = work.col_as_slice_mut(c);
                if running[c] {
                    for ((d, v), s) in dst.iter_mut().zip(&basis[c][j]).zip(&diag) {
                        *d = v * s;
                    }
                } else {
                    dst.iter_mut().for_each(|d| *d = 0.0);
                }
            }
            matvec(a, n, work.as_ref(), &mut prod);
            iterations += 1;
            for c in 0..k {
                if !running[c] {
                    continue;
                }
                let mut w: Vec<f64> = prod.col_as_slice(c).to_vec();
                let mut hc = vec![0.0; j + 2];
                for (i, v) in basis[c].iter().enumerate() {
                    let hij = dot(&w, v);
                    hc[i] = hij;
                    w.iter_mut().zip(v).for_each(|(wi, vi)| *wi -= hij * vi);
                }
                let wn = norm(&w);
                hc[j + 1] = wn;
                // Apply previous rotations, then a new one.
                for (i, &(cc, ss)) in cs[c].iter().enumerate() {
                    let (h0, h1) = (hc[i], hc[i + 1]);
                    hc[i] = cc * h0 + ss * h1;
                    hc[i + 1] = -ss * h0 + cc * h1;
                }
                let (h0, h1) = (hc[j], hc[j + 1]);
                let den = h0.hypot(h1);
                let (cc, ss) = if den > 0.0 {
                    (h0 / den, h1 / den)
                } else {
                    (1.0, 0.0)
                };
                hc[j] = den;
                hc[j + 1] = 0.0;
                cs[c].push((cc, ss));
                let gj = g[c][j];
                g[c][j] = cc * gj;
                g[c].push(-ss * gj);
                h[c].push(hc);
                let est = g[c][j + 1].abs() / bnorm[c];
                est_c[c] = est;
                if est <= opts.tol * 0.5 || wn <= 1e-300 {
                    running[c] = false;
                } else {
                    basis[c].push(w.iter().map(|v| v / wn).collect());
                }
            }
        }
        // Solve the triangular systems and update x = x + M^-1 V y.
        for c in 0..k {
            if !active[c] {
                continue;
            }
            let jn = h[c].len();
            let mut y = vec![0.0; jn];
            for i in (0..jn).rev() {
                let mut s = g[c][i];
                for (l, yl) in y.iter().enumerate().skip(i + 1) {
                    s -= h[c][l][i] * yl;
                }
                y[i] = if h[c][i][i] != 0.0 {
                    s / h[c][i][i]
                } else {
                    0.0
                };
            }
            let xc = x.col_as_slice_mut(c);
            for (i, yi) in y.iter().enumerate() {
                for ((xv, v), s) in xc.iter_mut().zip(&basis[c][i]).zip(&diag) {
                    *xv += yi * v * s;
                }
            }
        }
        // Converged by the residual recurrence: return without another product with A.
        if (0..k).all(|c| !active[c] || est_c[c] <= opts.tol * 0.5) {
            for c in 0..k {
                if active[c] {
                    resid[c] = est_c[c];
                }
            }
            return Ok(GmresResult {
                x,
                iterations,
                residuals: resid,
            });
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonally dominant non-symmetric test matrix, like a second-kind BEM system.
    fn test_system(n: usize) -> (Vec<f64>, Mat<f64>) {
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let x = ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5;
                a[i * n + j] = x / n as f64
                    + if i == j {
                        0.5 + 0.1 * (i % 3) as f64
                    } else {
                        0.0
                    };
            }
        }
        let b = Mat::from_fn(n, 3, |i, j| {
            ((i + 1) * (j + 2)) as f64 % 5.0 - 2.0 + j as f64
        });
        (a, b)
    }

    /// The residual `max |A X - B|` of a row-major system.
    fn residual(a: &[f64], n: usize, x: &Mat<f64>, b: &Mat<f64>) -> f64 {
        let mut r: f64 = 0.0;
        for j in 0..b.ncols() {
            for i in 0..n {
                let s: f64 = (0..n).map(|k| a[i * n + k] * x[(k, j)]).sum();
                r = r.max((s - b[(i, j)]).abs());
            }
        }
        r
    }

    #[test]
    fn spd_solve_solves_spd_and_falls_back_on_indefinite() {
        let n = 60;
        // The 1D Laplacian (SPD, condition ~n^2) and its negative (not positive definite).
        let lap: Vec<f64> = (0..n * n)
            .map(|k: usize| match (k / n).abs_diff(k % n) {
                0 => 2.0,
                1 => -1.0,
                _ => 0.0,
            })
            .collect();
        let (_, b) = test_system(n);
        let x = spd_solve(lap.clone(), n, &b).unwrap();
        assert!(residual(&lap, n, &x, &b) < 1e-10);
        let neg: Vec<f64> = lap.iter().map(|v| -v).collect();
        let x = spd_solve(neg.clone(), n, &b).unwrap();
        assert!(residual(&neg, n, &x, &b) < 1e-10);
    }

    #[test]
    fn gmres_matches_lu() {
        let n = 150;
        let (a, b) = test_system(n);
        let x_lu = lu_solve(a.clone(), n, &b).unwrap();
        let opts = GmresOptions {
            tol: 1e-12,
            restart: 7,
            max_iter: 500,
        };
        let r = gmres(&a, n, &b, &opts).unwrap();
        for c in 0..3 {
            for i in 0..n {
                assert!((r.x[(i, c)] - x_lu[(i, c)]).abs() < 1e-9, "{c} {i}");
            }
        }
        assert!(r.residuals.iter().all(|&v| v < 1e-11));
        // Zero right-hand side column.
        let z = Mat::<f64>::zeros(n, 2);
        let r = gmres(&a, n, &z, &opts).unwrap();
        assert_eq!(r.iterations, 0);
    }

    #[test]
    fn gmres_reports_non_convergence() {
        let n = 50;
        let (a, b) = test_system(n);
        let opts = GmresOptions {
            tol: 1e-14,
            restart: 2,
            max_iter: 3,
        };
        assert!(matches!(
            gmres(&a, n, &b, &opts),
            Err(SolveError::NotConverged { .. })
        ));
    }

    #[test]
    fn memory_estimates() {
        let need = memory_estimate(16000, 6, SolverUsed::Gmres, &GmresOptions::default());
        assert!(need > 2_048_000_000 && need < 3_000_000_000, "{need}");
        let lu = memory_estimate(16000, 6, SolverUsed::Lu, &GmresOptions::default());
        assert!(lu > 4_096_000_000);
        assert!(check_memory("x", need, Some(1 << 30)).is_err());
        assert!(check_memory("x", need, Some(1 << 34)).is_ok());
    }
}
