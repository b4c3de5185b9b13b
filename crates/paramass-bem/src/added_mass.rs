//! The 6x6 added-mass matrix of a rigid body in an unbounded ideal fluid (paper eq. 1).
//!
//! Order of the generalised velocity `u = (U1, U2, U3, W1, W2, W3)`: translation (surge, sway,
//! heave) then rotation (roll, pitch, yaw), in body axes, about a reference point. The fluid's
//! kinetic energy is `T = 1/2 u^T M u` (Lamb, *Hydrodynamics*, 6th ed., art. 121), so `M` is
//! symmetric and positive semi-definite. Units by block: kg (translation), kg m (coupling),
//! kg m^2 (rotation).
//!
//! Invariants: an [`AddedMass`] holds the matrix exactly as given (a boundary-element result is
//! not symmetrised on construction, so that its asymmetry stays visible as an error indicator);
//! [`AddedMass::symmetrized`] returns the symmetric part.

// Index loops read best for the small fixed-size matrix algebra here.
#![allow(clippy::needless_range_loop)]

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Names of the six rigid-body modes, in matrix order.
pub const MODE_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

/// A 6x6 added-mass matrix about a reference point, in SI units (kg, kg m, kg m^2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AddedMass {
    /// Row-major entries `lambda_ij` (0-based: `m[0][0]` is `lambda11`).
    pub m: [[f64; 6]; 6],
}

/// Result of [`AddedMass::check`]: how far the matrix is from a valid added-mass matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MatrixCheck {
    /// `max |m_ij - m_ji| / max |m_ij|` (0 for an exactly symmetric matrix). For a numerical
    /// (boundary-element) matrix this is an error indicator: the exact matrix is symmetric.
    pub relative_asymmetry: f64,
    /// The smallest eigenvalue of the symmetric part, divided by the largest absolute eigenvalue.
    /// A physical matrix has this `>= 0` (up to round-off).
    pub relative_min_eigenvalue: f64,
    /// Eigenvalues of the symmetric part, ascending, in mixed units (only their signs and ratios
    /// are meaningful when the matrix has both translation and rotation blocks).
    pub eigenvalues: [f64; 6],
}

impl MatrixCheck {
    /// True when the matrix is symmetric and positive semi-definite within `tol` (relative).
    pub fn is_valid(&self, tol: f64) -> bool {
        self.relative_asymmetry <= tol && self.relative_min_eigenvalue >= -tol
    }
}

/// Per-point mode data (potentials, normal velocities, densities of the six rigid-body modes)
/// about `P = O + r` from the same data about `O`: a unit rotation about `P` is the same
/// rotation about `O` plus the translation `omega x (O - P)`, so the rotational columns gain
/// `(e_k x (-r)) . t`, `t` the translational ones (the data are linear in the mode). Exact.
pub fn transfer_modes(data: &mut [[f64; 6]], r: DVec3) {
    let basis = [DVec3::X, DVec3::Y, DVec3::Z];
    for v in data.iter_mut() {
        let t = DVec3::new(v[0], v[1], v[2]);
        for k in 0..3 {
            v[3 + k] += (basis[k].cross(-r)).dot(t);
        }
    }
}

/// `[r]x`, the matrix with `[r]x v = r x v`.
fn skew(r: DVec3) -> [[f64; 3]; 3] {
    [[0.0, -r.z, r.y], [r.z, 0.0, -r.x], [-r.y, r.x, 0.0]]
}

fn matmul6(a: &[[f64; 6]; 6], b: &[[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut c = [[0.0; 6]; 6];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = (0..6).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose6(a: &[[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut t = [[0.0; 6]; 6];
    for (i, row) in a.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            t[j][i] = v;
        }
    }
    t
}

impl AddedMass {
    /// The zero matrix.
    pub const ZERO: AddedMass = AddedMass { m: [[0.0; 6]; 6] };

    /// Wraps a full matrix, unchanged.
    pub fn from_matrix(m: [[f64; 6]; 6]) -> Self {
        Self { m }
    }

    /// A diagonal matrix `diag(d)`.
    pub fn diagonal(d: [f64; 6]) -> Self {
        let mut m = [[0.0; 6]; 6];
        for (i, &v) in d.iter().enumerate() {
            m[i][i] = v;
        }
        Self { m }
    }

    /// A body of revolution whose symmetry axis is x, about a point on that axis
    /// (docs/physics.md section 1, [derived] from the rotational symmetry):
    /// non-zero entries `lambda11`, `lambda22 = lambda33`, `lambda55 = lambda66` and the coupling
    /// `lambda26 = lambda62 = -lambda35 = -lambda53`; `lambda44 = 0` (rotation about the axis of a
    /// body of revolution moves no ideal fluid).
    pub fn body_of_revolution(l11: f64, l22: f64, l55: f64, l26: f64) -> Self {
        let mut m = [[0.0; 6]; 6];
        m[0][0] = l11;
        m[1][1] = l22;
        m[2][2] = l22;
        m[4][4] = l55;
        m[5][5] = l55;
        m[1][5] = l26;
        m[5][1] = l26;
        m[2][4] = -l26;
        m[4][2] = -l26;
        Self { m }
    }

    /// Entry `lambda_ij` with 1-based indices as in the paper (`get(1, 1)` is `lambda11`).
    ///
    /// # Panics
    /// If `i` or `j` is outside `1..=6` (a programming error, never user input).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(
            (1..=6).contains(&i) && (1..=6).contains(&j),
            "indices are 1..=6"
        );
        self.m[i - 1][j - 1]
    }

    /// The symmetric part `(M + M^T) / 2`.
    pub fn symmetrized(&self) -> Self {
        let mut s = [[0.0; 6]; 6];
        for (i, row) in s.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = 0.5 * (self.m[i][j] + self.m[j][i]);
            }
        }
        Self { m: s }
    }

    /// The same body's matrix about another reference point.
    ///
    /// `r = P - O` is the new point `P` relative to the current one `O`, in the matrix's axes.
    /// Rigid-body kinematics give `U_O = U_P + omega x (O - P)`, i.e. `u_O = T u_P` with
    /// `T = [[I, [r]x], [0, I]]`, and equal kinetic energies give `M_P = T^T M_O T`
    /// (docs/physics.md section 1, [derived]). Exact, no assumption on the body.
    pub fn transfer(&self, r: DVec3) -> Self {
        let s = skew(r);
        let mut t = [[0.0; 6]; 6];
        for i in 0..6 {
            t[i][i] = 1.0;
        }
        for i in 0..3 {
            for j in 0..3 {
                t[i][3 + j] = s[i][j];
            }
        }
        Self {
            m: matmul6(&matmul6(&transpose6(&t), &self.m), &t),
        }
    }

    /// The same matrix in rotated axes.
    ///
    /// `q` is the rotation matrix (row-major) whose columns are the new axes expressed in the
    /// current axes, so that components transform as `v_old = q v_new`. Then
    /// `M_new = diag(q, q)^T M_old diag(q, q)` (docs/physics.md section 1). `q` must be orthogonal; this
    /// is not checked here (see [`is_rotation`]).
    pub fn rotate(&self, q: [[f64; 3]; 3]) -> Self {
        let mut r = [[0.0; 6]; 6];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = q[i][j];
                r[3 + i][3 + j] = q[i][j];
            }
        }
        Self {
            m: matmul6(&matmul6(&transpose6(&r), &self.m), &r),
        }
    }

    /// Asymmetry and definiteness of the matrix (see [`MatrixCheck`]).
    pub fn check(&self) -> MatrixCheck {
        let scale = self
            .m
            .iter()
            .flatten()
            .fold(0.0_f64, |a, &v| a.max(v.abs()));
        let mut asym = 0.0_f64;
        for i in 0..6 {
            for j in 0..6 {
                asym = asym.max((self.m[i][j] - self.m[j][i]).abs());
            }
        }
        let eig = symmetric_eigenvalues(self.symmetrized().m);
        let emax = eig.iter().fold(0.0_f64, |a, &v| a.max(v.abs()));
        MatrixCheck {
            relative_asymmetry: if scale > 0.0 { asym / scale } else { 0.0 },
            relative_min_eigenvalue: if emax > 0.0 { eig[0] / emax } else { 0.0 },
            eigenvalues: eig,
        }
    }

    /// Largest absolute difference between two matrices, entry by entry.
    pub fn max_abs_diff(&self, other: &AddedMass) -> f64 {
        let mut d = 0.0_f64;
        for i in 0..6 {
            for j in 0..6 {
                d = d.max((self.m[i][j] - other.m[i][j]).abs());
            }
        }
        d
    }

    /// Entry-wise sum.
    pub fn add(&self, other: &AddedMass) -> AddedMass {
        let mut m = self.m;
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v += other.m[i][j];
            }
        }
        AddedMass { m }
    }

    /// Entry-wise product with a scalar.
    pub fn scale(&self, s: f64) -> AddedMass {
        let mut m = self.m;
        m.iter_mut().flatten().for_each(|v| *v *= s);
        AddedMass { m }
    }
}

/// True when `q` is orthogonal with determinant +1, within `tol`.
pub fn is_rotation(q: [[f64; 3]; 3], tol: f64) -> bool {
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| q[k][i] * q[k][j]).sum();
            let expect = if i == j { 1.0 } else { 0.0 };
            if (dot - expect).abs() > tol {
                return false;
            }
        }
    }
    let det = q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1])
        - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0])
        + q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
    (det - 1.0).abs() <= tol
}

/// Eigenvalues of a symmetric 6x6 matrix, ascending, by cyclic Jacobi rotations
/// (Golub & Van Loan, *Matrix Computations*, 4th ed., sec. 8.5). Converges quadratically; the
/// sweep limit is far above what a 6x6 needs.
fn symmetric_eigenvalues(mut a: [[f64; 6]; 6]) -> [f64; 6] {
    const N: usize = 6;
    for _sweep in 0..100 {
        let off: f64 = (0..N)
            .flat_map(|i| (0..N).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let diag: f64 = (0..N).map(|i| a[i][i] * a[i][i]).sum();
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..N {
            for q in p + 1..N {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    let mut e = [0.0; 6];
    for (i, v) in e.iter_mut().enumerate() {
        *v = a[i][i];
    }
    e.sort_by(|x, y| x.total_cmp(y));
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Hand-derived (docs/physics.md section 1): a sphere of added mass m about its centre, moved to
    /// P = O + (0, 0, d), has lambda44 = lambda55 = m d^2, lambda15 = -m d, lambda24 = +m d.
    #[test]
    fn sphere_transfer_matches_hand_derivation() {
        let (m, d) = (2.5, 0.4);
        let a = AddedMass::diagonal([m, m, m, 0.0, 0.0, 0.0]).transfer(DVec3::new(0.0, 0.0, d));
        assert_relative_eq!(a.get(4, 4), m * d * d, max_relative = 1e-14);
        assert_relative_eq!(a.get(5, 5), m * d * d, max_relative = 1e-14);
        assert_eq!(a.get(6, 6), 0.0);
        assert_relative_eq!(a.get(1, 5), -m * d, max_relative = 1e-14);
        assert_relative_eq!(a.get(5, 1), -m * d, max_relative = 1e-14);
        assert_relative_eq!(a.get(2, 4), m * d, max_relative = 1e-14);
        assert_eq!(a.get(1, 4), 0.0);
        assert_eq!(a.get(3, 4), 0.0);
        for i in 1..=3 {
            assert_eq!(a.get(i, i), m);
        }
    }

    /// Hand-derived: about P = O + (0, d, 0), a yaw rate W3 moves O with
    /// `omega x (O - P) = (d W3, 0, 0)`, so a surge-only matrix has kinetic energy
    /// `1/2 m (U1 + d W3)^2`: lambda16 = +m d, lambda66 = m d^2.
    #[test]
    fn transfer_along_y_gives_yaw_coupling() {
        let (m, d) = (3.0, 1.5);
        let a = AddedMass::diagonal([m, 0.0, 0.0, 0.0, 0.0, 0.0]).transfer(DVec3::new(0.0, d, 0.0));
        assert_relative_eq!(a.get(1, 6), m * d, max_relative = 1e-14);
        assert_relative_eq!(a.get(6, 6), m * d * d, max_relative = 1e-14);
        assert_eq!(a.get(5, 5), 0.0);
    }

    #[test]
    fn transfer_there_and_back_is_identity() {
        let a = AddedMass::body_of_revolution(1.0, 2.0, 0.3, 0.1);
        let r = DVec3::new(0.3, -0.2, 0.7);
        let b = a.transfer(r).transfer(-r);
        assert!(a.max_abs_diff(&b) < 1e-14);
    }

    #[test]
    fn body_of_revolution_is_invariant_under_rotation_about_its_axis() {
        let a = AddedMass::body_of_revolution(1.0, 2.0, 0.3, 0.1);
        let t: f64 = 0.83;
        let q = [
            [1.0, 0.0, 0.0],
            [0.0, t.cos(), -t.sin()],
            [0.0, t.sin(), t.cos()],
        ];
        assert!(is_rotation(q, 1e-12));
        let b = a.rotate(q);
        assert!(a.max_abs_diff(&b) < 1e-14, "{:?}", b);
    }

    /// A quarter turn about z maps the x axis onto y: lambda11 becomes lambda22.
    #[test]
    fn quarter_turn_swaps_axes() {
        let a = AddedMass::diagonal([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // new x = old y, new y = -old x, new z = old z (columns are new axes in old components).
        let q = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let b = a.rotate(q);
        assert_relative_eq!(b.get(1, 1), 2.0);
        assert_relative_eq!(b.get(2, 2), 1.0);
        assert_relative_eq!(b.get(4, 4), 5.0);
        assert_relative_eq!(b.get(5, 5), 4.0);
    }

    #[test]
    fn check_reports_asymmetry_and_negative_eigenvalue() {
        let good = AddedMass::diagonal([1.0, 1.0, 1.0, 0.1, 0.2, 0.3]);
        let c = good.check();
        assert_eq!(c.relative_asymmetry, 0.0);
        assert_relative_eq!(c.eigenvalues[0], 0.1, max_relative = 1e-12);
        assert!(c.is_valid(1e-12));

        let mut m = good.m;
        m[0][1] = 0.05;
        let c = AddedMass::from_matrix(m).check();
        assert_relative_eq!(c.relative_asymmetry, 0.05, max_relative = 1e-12);
        assert!(!c.is_valid(1e-3));

        let neg = AddedMass::diagonal([1.0, -0.5, 1.0, 0.0, 0.0, 0.0]);
        let c = neg.check();
        assert_relative_eq!(c.relative_min_eigenvalue, -0.5, max_relative = 1e-12);
        assert!(!c.is_valid(1e-6));
    }

    #[test]
    fn jacobi_eigenvalues_of_coupled_matrix() {
        // [[2,1],[1,2]] has eigenvalues 1 and 3; embed in a 6x6.
        let mut m = [[0.0; 6]; 6];
        m[0][0] = 2.0;
        m[1][1] = 2.0;
        m[0][1] = 1.0;
        m[1][0] = 1.0;
        for (i, v) in [5.0, 6.0, 7.0, 8.0].iter().enumerate() {
            m[2 + i][2 + i] = *v;
        }
        let e = symmetric_eigenvalues(m);
        let expect = [1.0, 3.0, 5.0, 6.0, 7.0, 8.0];
        for (a, b) in e.iter().zip(expect) {
            assert_relative_eq!(*a, b, max_relative = 1e-12);
        }
    }
}
