//! Azimuthal Fourier components of the free-space Green's function `1/(4 pi R)` and of
//! `1/(4 pi R^3)` for two points in a meridian plane ("ring kernels").
//!
//! For a field point `(x, r)` and a source ring `(x', r')` with `psi = theta - theta'`,
//! `R^2 = (x - x')^2 + r^2 + r'^2 - 2 r r' cos(psi)`. With `psi = pi - 2t`,
//! `R^2 = a (1 - m sin^2 t)`, `a = (x - x')^2 + (r + r')^2`, `m = 4 r r' / a` (the parameter
//! `k^2` of the complete elliptic integrals) and the complementary parameter
//! `m1 = 1 - m = ((x - x')^2 + (r - r')^2) / a`, which is computed directly from the geometry
//! (never as `1 - m`) so that the kernels stay accurate next to the logarithmic singularity.
//!
//! Then (Gradshteyn & Ryzhik 2.58x, 3.67x; Abramowitz & Stegun 17.3):
//! `(1/4pi) int_0^{2pi} cos(n psi) R^{-2p} dpsi = (1 / (pi a^p)) int_0^{pi/2} c_n(t) (1 - m sin^2 t)^{-p} dt`
//! with `c_0 = 1`, `c_1 = cos psi = 2 s^2 - 1`, `c_2 = cos 2psi = 8 s^4 - 8 s^2 + 1`, `s = sin t`.
//! The `t` integrals of `s^{2j} / Delta` and `s^{2j} / Delta^3` (`Delta = sqrt(1 - m s^2)`) are
//! the standard reductions to `K(m)` and `E(m)` (Byrd & Friedman 281.xx):
//! `int 1/D = K`, `int s^2/D = (K - E)/m`, `int s^4/D = ((2 + m) K - 2 (1 + m) E) / (3 m^2)`,
//! `int 1/D^3 = E/m1`, `int s^2/D^3 = (E/m1 - K)/m`, `int s^4/D^3 = ((2 - m) E/m1 - 2K)/m^2`.
//! For small `m` (distant or near-axis pairs) those closed forms cancel; there the binomial series
//! `(1 - m s^2)^{-p} = sum_k (p)_k / k! m^k s^{2k}` is integrated term by term with Wallis'
//! integrals `W_k = int_0^{pi/2} sin^{2k} = (pi/2) (2k-1)!!/(2k)!!`, and the polynomial
//! combinations are reduced to exact rational multiples of `W_k` (no cancellation).

use std::f64::consts::PI;

/// Complete elliptic integrals of the first and second kind, `K(m)` and `E(m)`, by the
/// arithmetic-geometric mean (Abramowitz & Stegun 17.6.1-17.6.4; King's method):
/// `K = pi / (2 AGM(1, sqrt(m1)))`, `E = K (1 - sum_{n>=0} 2^{n-1} c_n^2)`, `c_0^2 = m`,
/// `c_{n+1} = (a_n - b_n) / 2`. The crate's only implementation (the mesh families' `E(m)` of
/// [`crate::mesh::families::elliptic_e`] calls it).
///
/// `m` and `m1 = 1 - m` are both passed so that the caller can compute each one accurately
/// (near `m -> 1` the complementary parameter carries the information). Valid for
/// `0 <= m <= 1`; `m1 = 0` is clamped to `1e-300` (`K` large but finite, `E = 1`). Quadratic
/// convergence: the iteration stops after the step whose `|c_n| <= 1e-15 a_n` (the next terms are
/// below `1e-30`), about 6 steps for double precision unless `m1` is extremely small. Accuracy
/// against 30-digit references (mpmath) on `m1` in `[1e-14, 1]`: `K` within 5e-16 relative, `E`
/// within 1e-15 for `m1 > 1e-3` and within 4e-15 down to `m1 = 1e-14` (the cancellation in
/// `1 - sum` grows like `K(m)` times the round-off).
pub fn ellip_ke(m: f64, m1: f64) -> (f64, f64) {
    let mut a = 1.0_f64;
    let mut b = m1.max(1e-300).sqrt();
    let mut sum = 0.5 * m;
    let mut pow = 0.5;
    for _ in 0..60 {
        let c = 0.5 * (a - b);
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
        pow *= 2.0;
        sum += pow * c * c;
        // Stopping on `a == b` instead can loop on a one-ulp difference while `pow` doubles
        // (an error of 1e-14 in `E`).
        if c.abs() <= 1e-15 * a {
            break;
        }
    }
    let k = PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// Ring kernels at one pair of meridian points.
///
/// `j[n] = (1/4pi) int_0^{2pi} cos(n psi) / R dpsi` (n = 0, 1, 2);
/// `l0`, `l1`: the same with `1/R^3` (n = 0, 1);
/// `d0 = (1/4pi) int (cos psi - 1) / R^3 dpsi`,
/// `d1 = (1/4pi) int ((1 + cos 2psi)/2 - cos psi) / R^3 dpsi`
/// (the combinations of the double-layer kernel that are only logarithmically singular).
#[derive(Debug, Clone, Copy)]
pub struct RingKernels {
    pub j: [f64; 3],
    pub l0: f64,
    pub l1: f64,
    pub d0: f64,
    pub d1: f64,
}

/// Geometry of a pair: `(a, m, m1)`.
#[inline]
pub fn pair_params(x: f64, r: f64, xs: f64, rs: f64) -> (f64, f64, f64) {
    let dx2 = (x - xs) * (x - xs);
    let a = dx2 + (r + rs) * (r + rs);
    let m = 4.0 * r * rs / a;
    let m1 = (dx2 + (r - rs) * (r - rs)) / a;
    (a, m, m1.max(1e-300))
}

/// Below this parameter the series are used (terms decay like `m^k`).
const SERIES_LIMIT: f64 = 0.2;

/// Single-layer ring kernels `J_0, J_1, J_2` only (all that the doublet-sheet Galerkin form needs).
#[inline]
pub fn single_layer(x: f64, r: f64, xs: f64, rs: f64) -> [f64; 3] {
    let (a, m, m1) = pair_params(x, r, xs, rs);
    let f = 1.0 / (PI * a.sqrt());
    if m < SERIES_LIMIT {
        // p = 1/2 series: coefficients (1/2)_k / k!.
        let mut ck = 1.0;
        let mut wk = PI / 2.0;
        let mut mk = 1.0;
        let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
        for k in 0..60 {
            let kf = k as f64;
            let t = ck * mk * wk;
            s0 += t;
            s1 += t * kf / (kf + 1.0);
            s2 += t * kf * (kf - 1.0) / ((kf + 1.0) * (kf + 2.0));
            if t < 1e-17 * s0 {
                break;
            }
            ck *= (0.5 + kf) / (kf + 1.0);
            wk *= (2.0 * kf + 1.0) / (2.0 * kf + 2.0);
            mk *= m;
        }
        [f * s0, f * s1, f * s2]
    } else {
        let (k, e) = ellip_ke(m, m1);
        let b1 = ((2.0 - m) * k - 2.0 * e) / m;
        let b2 = ((3.0 * m * m - 16.0 * m + 16.0) * k + (8.0 * m - 16.0) * e) / (3.0 * m * m);
        [f * k, f * b1, f * b2]
    }
}

/// All ring kernels (single and double layer), see [`RingKernels`].
#[inline]
pub fn ring_kernels(x: f64, r: f64, xs: f64, rs: f64) -> RingKernels {
    let (a, m, m1) = pair_params(x, r, xs, rs);
    let f = 1.0 / (PI * a.sqrt());
    let g = f / a;
    if m < SERIES_LIMIT {
        let mut ch = 1.0; // (1/2)_k / k!
        let mut c3 = 1.0; // (3/2)_k / k!
        let mut wk = PI / 2.0;
        let mut mk = 1.0;
        let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
        let (mut t0, mut t1, mut u0, mut u1) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..80 {
            let kf = k as f64;
            let th = ch * mk * wk;
            let t3 = c3 * mk * wk;
            let g1 = kf / (kf + 1.0);
            let g2 = kf * (kf - 1.0) / ((kf + 1.0) * (kf + 2.0));
            s0 += th;
            s1 += th * g1;
            s2 += th * g2;
            t0 += t3;
            t1 += t3 * g1;
            u0 += -t3 / (kf + 1.0);
            u1 += t3 * (1.0 - kf) / ((kf + 1.0) * (kf + 2.0));
            if t3 < 1e-17 * t0 {
                break;
            }
            ch *= (0.5 + kf) / (kf + 1.0);
            c3 *= (1.5 + kf) / (kf + 1.0);
            wk *= (2.0 * kf + 1.0) / (2.0 * kf + 2.0);
            mk *= m;
        }
        RingKernels {
            j: [f * s0, f * s1, f * s2],
            l0: g * t0,
            l1: g * t1,
            d0: g * u0,
            d1: g * u1,
        }
    } else {
        let (k, e) = ellip_ke(m, m1);
        let b1 = ((2.0 - m) * k - 2.0 * e) / m;
        let b2 = ((3.0 * m * m - 16.0 * m + 16.0) * k + (8.0 * m - 16.0) * e) / (3.0 * m * m);
        let a0 = e / m1;
        let a1 = ((2.0 - m) * e / m1 - 2.0 * k) / m;
        let dd0 = 2.0 * (e - k) / m;
        let dd1 = (2.0 * (4.0 - m) * e - (8.0 - 6.0 * m) * k) / (m * m);
        RingKernels {
            j: [f * k, f * b1, f * b2],
            l0: g * a0,
            l1: g * a1,
            d0: g * dd0,
            d1: g * dd1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct trapezoidal quadrature of the ring integrals (spectrally accurate for a periodic,
    /// smooth integrand when the points are apart): an independent check of both branches.
    fn brute(x: f64, r: f64, xs: f64, rs: f64) -> RingKernels {
        let n = 20000;
        let mut j = [0.0; 3];
        let (mut l0, mut l1, mut d0, mut d1) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let psi = 2.0 * PI * (i as f64) / (n as f64);
            let rr = ((x - xs).powi(2) + r * r + rs * rs - 2.0 * r * rs * psi.cos()).sqrt();
            let w = 2.0 * PI / (n as f64) / (4.0 * PI);
            for (k, jk) in j.iter_mut().enumerate() {
                *jk += w * (k as f64 * psi).cos() / rr;
            }
            let r3 = rr * rr * rr;
            l0 += w / r3;
            l1 += w * psi.cos() / r3;
            d0 += w * (psi.cos() - 1.0) / r3;
            d1 += w * ((1.0 + (2.0 * psi).cos()) / 2.0 - psi.cos()) / r3;
        }
        RingKernels { j, l0, l1, d0, d1 }
    }

    #[test]
    fn elliptic_known_values() {
        // A&S table 17.1: K(0.5) = 1.854074677301372, E(0.5) = 1.350643881047675; K(0) = E(0) =
        // pi/2, E(1) = 1; near m = 1 (m1 = 1e-12, mpmath): K = 15.201804919087715,
        // E = 1.0000000000073509.
        let (k, e) = ellip_ke(0.5, 0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14);
        let (k, e) = ellip_ke(0.0, 1.0);
        assert!((k - PI / 2.0).abs() < 1e-15 && (e - PI / 2.0).abs() < 1e-15);
        let (_, e) = ellip_ke(1.0, 0.0);
        assert!((e - 1.0).abs() < 1e-14, "{e}");
        let (k, e) = ellip_ke(1.0 - 1e-12, 1e-12);
        assert!((k / 15.201_804_919_087_715 - 1.0).abs() < 1e-15, "{k}");
        assert!((e - 1.000_000_000_007_351).abs() < 2e-15, "{e}");
    }

    #[test]
    fn kernels_match_direct_quadrature_in_both_branches() {
        for &(x, r, xs, rs) in &[
            (0.0, 1.0, 0.3, 0.8),   // m close to 1
            (0.0, 1.0, 2.0, 0.5),   // moderate m
            (0.0, 0.05, 1.0, 1.0),  // series branch
            (0.1, 0.7, -0.4, 0.02), // series branch, near axis
            (0.0, 1.0, 0.0, 0.6),
        ] {
            let a = ring_kernels(x, r, xs, rs);
            let b = brute(x, r, xs, rs);
            let s = single_layer(x, r, xs, rs);
            for (k, (&jk, &sk)) in a.j.iter().zip(&s).enumerate() {
                assert!((jk - b.j[k]).abs() < 1e-12 * b.j[0], "j{k} {a:?} {b:?}");
                assert!((sk - b.j[k]).abs() < 1e-12 * b.j[0]);
            }
            for (p, q) in [(a.l0, b.l0), (a.l1, b.l1), (a.d0, b.d0), (a.d1, b.d1)] {
                assert!((p - q).abs() < 1e-11 * b.l0, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn branches_agree_at_the_switch() {
        // Choose r' so that m is just below and just above the switch value.
        for &m in &[SERIES_LIMIT * (1.0 - 1e-9), SERIES_LIMIT * (1.0 + 1e-9)] {
            // m = 4 r r' / ((r + r')^2 + dx^2) with r = r' = 1: dx^2 = 4/m - 4.
            let dx = (4.0 / m - 4.0).sqrt();
            let a = ring_kernels(0.0, 1.0, dx, 1.0);
            let b = brute(0.0, 1.0, dx, 1.0);
            assert!((a.j[2] - b.j[2]).abs() < 1e-12 * b.j[0]);
            assert!((a.d1 - b.d1).abs() < 1e-12 * b.l0);
        }
    }
}
