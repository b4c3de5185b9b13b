//! Small numerical tools for the axisymmetric solvers: Gauss-Legendre rules, graded rules for
//! (nearly) logarithmically singular integrands, and the dense LU entry point of the axisymmetric
//! solvers (faer underneath).

use std::f64::consts::PI;

/// An `n`-point Gauss-Legendre rule on `[0, 1]`: nodes and weights.
///
/// Nodes are the roots of the Legendre polynomial `P_n`, found by Newton's method from the
/// asymptotic guess `cos(pi (i + 3/4) / (n + 1/2))`; weights `2 / ((1 - x^2) P_n'(x)^2)`
/// (Abramowitz & Stegun 25.4.29), mapped to `[0, 1]`. Exact for polynomials of degree `2n - 1`.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let p = if n == 0 { 1.0 } else { p1 };
            let pm1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * p - pm1) / (x * x - 1.0);
            let dx = p / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 - x), 0.5 * w));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// A rule on `[0, 1]` graded toward 0: `v = t^q` with `t` Gauss-Legendre, weight `q t^(q-1) w`.
///
/// The substitution turns an integrand with a logarithmic singularity at 0 (or a near
/// singularity at distance `d` from 0) into a smooth one of the same integral: `v^(q-1) ln v` is
/// `q - 2` times differentiable, so Gauss converges at a high algebraic rate
/// (Davis & Rabinowitz, *Methods of Numerical Integration*, 2nd ed., sec. 2.12.7).
pub fn graded(n: usize, q: i32) -> Vec<(f64, f64)> {
    gauss_legendre(n)
        .into_iter()
        .map(|(t, w)| (t.powi(q), w * q as f64 * t.powi(q - 1)))
        .collect()
}

/// Quadrature rules shared by one solve.
#[derive(Debug, Clone)]
pub struct Rules {
    /// Plain Gauss rule for well-separated element pairs.
    pub far: Vec<(f64, f64)>,
    /// Plain Gauss rule with more points for moderately near pairs.
    pub mid: Vec<(f64, f64)>,
    /// Graded rule (toward 0) for the inner integral next to its singular point.
    pub inner: Vec<(f64, f64)>,
    /// Graded rule (toward 0) for the outer integral of adjacent/self pairs.
    pub outer: Vec<(f64, f64)>,
}

impl Rules {
    /// The default rules (tuned so that quadrature errors stay well below discretisation errors
    /// at the element counts used in practice; see AXISYM.md).
    pub fn standard() -> Self {
        Rules {
            far: gauss_legendre(3),
            mid: gauss_legendre(6),
            inner: graded(10, 5),
            outer: graded(6, 3),
        }
    }

    /// Nodes of `[0, 1]` for a rule graded toward a point `u0` in `[0, 1]` (split there).
    pub fn split_at(&self, u0: f64, rule: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
        out.clear();
        let u0 = u0.clamp(0.0, 1.0);
        if u0 > 1e-14 {
            for &(v, w) in rule {
                out.push((u0 - u0 * v, u0 * w));
            }
        }
        if u0 < 1.0 - 1e-14 {
            let l = 1.0 - u0;
            for &(v, w) in rule {
                out.push((u0 + l * v, l * w));
            }
        }
    }
}

/// Error from [`lu_solve`]: the matrix is numerically singular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularMatrix;

/// Solves `A X = B` for dense row-major `A` (`n x n`) and `B` (`n x nrhs`, row-major), in place:
/// `B` is overwritten with `X`. LU factorisation with partial pivoting (Golub & Van Loan,
/// alg. 3.4.1) by faer, the crate's one dense solver (the same factorisation as
/// [`crate::solve::lu_solve`]). The matrix is reported singular when it is empty of finite
/// nonzero entries, when a pivot of `U` is at most `1e-14` times the largest entry of `A`, or
/// when the solution is not finite. `a` is left unchanged.
pub fn lu_solve(a: &mut [f64], n: usize, b: &mut [f64], nrhs: usize) -> Result<(), SingularMatrix> {
    if a.len() != n * n || b.len() != n * nrhs {
        return Err(SingularMatrix);
    }
    let scale = a.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
        return Err(SingularMatrix);
    }
    use faer::prelude::*;
    let lu = faer::MatRef::from_row_major_slice(a, n, n).partial_piv_lu();
    let u = lu.U();
    if (0..n).any(|k| {
        let piv = u[(k, k)].abs();
        piv.is_nan() || piv <= 1e-14 * scale
    }) {
        return Err(SingularMatrix);
    }
    let rhs = faer::Mat::from_fn(n, nrhs, |i, j| b[i * nrhs + j]);
    let x = lu.solve(&rhs);
    for i in 0..n {
        for j in 0..nrhs {
            let v = x[(i, j)];
            if !v.is_finite() {
                return Err(SingularMatrix);
            }
            b[i * nrhs + j] = v;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_integrates_polynomials_exactly() {
        for n in 1..12 {
            let rule = gauss_legendre(n);
            for deg in 0..2 * n {
                let s: f64 = rule.iter().map(|(x, w)| w * x.powi(deg as i32)).sum();
                assert!(
                    (s - 1.0 / (deg as f64 + 1.0)).abs() < 1e-14,
                    "n {n} deg {deg}"
                );
            }
        }
    }

    #[test]
    fn graded_rule_integrates_log() {
        // int_0^1 ln v dv = -1.
        let s: f64 = graded(10, 5).iter().map(|(v, w)| w * v.ln()).sum();
        assert!((s + 1.0).abs() < 1e-8, "{s}");
    }

    #[test]
    fn lu_solves_a_small_system() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum())
            .collect();
        lu_solve(&mut a, 3, &mut b, 1).unwrap();
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
        let mut z = vec![1.0, 2.0, 2.0, 4.0];
        let mut b = vec![1.0, 1.0];
        assert_eq!(lu_solve(&mut z, 2, &mut b, 1), Err(SingularMatrix));
    }
}
