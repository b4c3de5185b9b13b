//! Mesh-convergence studies: solve a generated shape at several resolutions, estimate the
//! observed order of convergence and Richardson-extrapolate the added-mass matrix.
//!
//! With a mesh size `h` (here `sqrt(mean panel area)`) and a discretisation error
//! `M(h) = M* + C h^p + ...`, three levels give the observed order
//! `p = ln(|M1 - M2| / |M2 - M3|) / ln(h1 / h2)` (levels with a constant ratio `h1/h2 = h2/h3`;
//! the norm is the largest entry difference), and two levels give Richardson's extrapolation
//! `M* ~ M_fine + (M_fine - M_coarse) / ((h_coarse / h_fine)^p - 1)` (Richardson 1911;
//! Roache 1998, *Verification and Validation in Computational Science*, ch. 5).
//! The extrapolation uses the formulation's nominal order (2 for the direct formulation on a
//! smooth body, 1 for the source formulation) unless told otherwise, or, with three or more
//! levels, the observed order when it lies in `[0.5, 3]` and differs from the nominal one by
//! more than 0.5 (bodies with edges and corners converge at about first order). Near the
//! nominal value the observed order is only reported, because it is noisy when the errors are
//! small.

use crate::formulation::{solve_closed, BemError, Formulation, Options, Solution};
use crate::mesh::{Mesh, MeshError};
use crate::AddedMass;

/// One level of a study.
#[derive(Debug, Clone)]
pub struct Level {
    /// The resolution parameter passed to the generator.
    pub resolution: usize,
    /// Number of panels.
    pub panels: usize,
    /// Mesh size `sqrt(total area / panels)`, m.
    pub h: f64,
    /// The solution.
    pub solution: Solution,
}

/// Result of [`study`].
#[derive(Debug, Clone)]
pub struct Study {
    /// Levels, coarse to fine.
    pub levels: Vec<Level>,
    /// Observed order from the three finest levels (`None` with fewer than three levels or
    /// when the differences do not decrease).
    pub observed_order: Option<f64>,
    /// The order used for the extrapolation.
    pub order_used: f64,
    /// Richardson-extrapolated matrix from the two finest levels (the finest matrix itself
    /// with a single level).
    pub extrapolated: AddedMass,
}

/// The nominal order of a formulation on a smooth closed body.
pub fn nominal_order(f: Formulation) -> f64 {
    match f {
        Formulation::Direct => 2.0,
        Formulation::Source => 1.0,
    }
}

/// Observed order from three matrices at sizes `h` (coarse to fine).
pub fn observed_order(m: [&AddedMass; 3], h: [f64; 3]) -> Option<f64> {
    let d1 = m[0].max_abs_diff(m[1]);
    let d2 = m[1].max_abs_diff(m[2]);
    if !(d1 > 0.0 && d2 > 0.0) || d2 >= d1 {
        return None;
    }
    // Geometric mean ratio of the two steps.
    let r = ((h[0] / h[1]) * (h[1] / h[2])).sqrt();
    Some((d1 / d2).ln() / r.ln())
}

/// The order to extrapolate with: the observed one when it is plausible (`[0.5, 3]`) and differs
/// from the nominal order by more than 0.5 (bodies with edges and corners converge at about
/// first order; Roache 1998, sec. 5.4), else the nominal order (the observed order is noisy
/// when the errors are small).
pub fn order_to_use(observed: Option<f64>, nominal: f64) -> f64 {
    match observed {
        Some(p) if (0.5..=3.0).contains(&p) && (p - nominal).abs() > 0.5 => p,
        _ => nominal,
    }
}

/// Richardson extrapolation of two matrices at sizes `h_coarse > h_fine` with order `p`.
pub fn richardson(
    coarse: &AddedMass,
    fine: &AddedMass,
    h_coarse: f64,
    h_fine: f64,
    p: f64,
) -> AddedMass {
    let f = 1.0 / ((h_coarse / h_fine).powf(p) - 1.0);
    fine.add(&fine.add(&coarse.scale(-1.0)).scale(f))
}

/// Observed order `p` of a scalar sequence `f` at mesh sizes `h1 > h2 > h3` (any ratios), from
/// the model `f(h) = f* + C h^p`: solves `(f2 - f1) / (f3 - f2) = (h1^p - h2^p) / (h2^p - h3^p)`
/// for `p` by bisection on `[0.2, 6]` (Roache 1998, sec. 5.4, the non-constant-ratio form).
/// With a constant ratio `r = h1/h2 = h2/h3` this is `ln((f1 - f2) / (f2 - f3)) / ln r`.
/// Returns `None` when the differences are not finite, vanish, or change sign (no monotone
/// convergence), or when no root lies in the bracket.
pub fn observed_order_scalar(h: [f64; 3], f: [f64; 3]) -> Option<f64> {
    let (d1, d2) = (f[1] - f[0], f[2] - f[1]);
    if !(d1.is_finite() && d2.is_finite()) || d1 == 0.0 || d2 == 0.0 || (d1 > 0.0) != (d2 > 0.0) {
        return None;
    }
    if !(h[0] > h[1] && h[1] > h[2] && h[2] > 0.0) {
        return None;
    }
    let target = d1 / d2;
    let g = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - target;
    let (mut lo, mut hi) = (0.2, 6.0);
    if g(lo) * g(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Richardson extrapolation of a scalar: `f_fine + (f_fine - f_coarse) / ((h_coarse / h_fine)^p - 1)`
/// (Richardson 1911), the scalar form of [`richardson`].
pub fn richardson_scalar(f_coarse: f64, f_fine: f64, h_coarse: f64, h_fine: f64, p: f64) -> f64 {
    f_fine + (f_fine - f_coarse) / ((h_coarse / h_fine).powf(p) - 1.0)
}

/// Solves `generate(r)` (a mesh generator, e.g. `|f| icosphere(1.0, f)`) for each resolution in `resolutions` (coarse to fine) and extrapolates.
/// `order` overrides the nominal order used by the extrapolation.
/// The levels are solved without the direct method's corrections ([`Options::corrections`]
/// set to `false`): the plain constant-panel results converge at a clean second order, which
/// is what Richardson extrapolation needs (the corrected ones converge at second order too,
/// but with competing higher-order terms on coarse meshes).
pub fn study<F>(
    generate: F,
    resolutions: &[usize],
    opts: &Options,
    order: Option<f64>,
) -> Result<Study, BemError>
where
    F: Fn(usize) -> Result<Mesh, MeshError>,
{
    let plain = Options {
        corrections: false,
        ..*opts
    };
    let mut levels = Vec::with_capacity(resolutions.len());
    for &r in resolutions {
        let mesh = generate(r)?;
        let solution = solve_closed(&mesh, &plain)?;
        levels.push(Level {
            resolution: r,
            panels: mesh.len(),
            h: (mesh.area() / mesh.len() as f64).sqrt(),
            solution,
        });
    }
    let k = levels.len();
    if k == 0 {
        return Err(BemError::Invalid(
            "a convergence study needs at least one level".into(),
        ));
    }
    let observed = if k >= 3 {
        let l = &levels[k - 3..];
        observed_order(
            [
                &l[0].solution.added_mass,
                &l[1].solution.added_mass,
                &l[2].solution.added_mass,
            ],
            [l[0].h, l[1].h, l[2].h],
        )
    } else {
        None
    };
    let nominal = nominal_order(opts.formulation);
    let order_used = order.unwrap_or(order_to_use(observed, nominal));
    let extrapolated = if k >= 2 {
        let (c, f) = (&levels[k - 2], &levels[k - 1]);
        richardson(
            &c.solution.added_mass,
            &f.solution.added_mass,
            c.h,
            f.h,
            order_used,
        )
    } else {
        levels[0].solution.added_mass
    };
    Ok(Study {
        levels,
        observed_order: observed,
        order_used,
        extrapolated,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_removes_a_pure_power_law() {
        let exact = AddedMass::diagonal([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]);
        let err = AddedMass::diagonal([0.5, -0.2, 0.1, 0.0, 0.01, 0.0]);
        let at = |h: f64| exact.add(&err.scale(h * h));
        let hs = [0.4, 0.2, 0.1];
        let p = observed_order([&at(hs[0]), &at(hs[1]), &at(hs[2])], hs).unwrap();
        assert!((p - 2.0).abs() < 1e-10);
        let ex = richardson(&at(0.2), &at(0.1), 0.2, 0.1, 2.0);
        assert!(ex.max_abs_diff(&exact) < 1e-12);
        // A first-order law: observed order 1, and Richardson with p = 1 recovers the limit.
        let lin = |h: f64| exact.add(&err.scale(h));
        let p = observed_order([&lin(hs[0]), &lin(hs[1]), &lin(hs[2])], hs).unwrap();
        assert!((p - 1.0).abs() < 1e-10);
        let ex = richardson(&lin(0.2), &lin(0.1), 0.2, 0.1, p);
        assert!(ex.max_abs_diff(&exact) < 1e-12);
    }

    #[test]
    fn scalar_order_and_richardson_recover_a_power_law_at_uneven_ratios() {
        let hs = [0.5, 0.3, 0.12];
        let f = hs.map(|h: f64| 2.0 + 0.7 * h.powf(1.5));
        let p = observed_order_scalar(hs, f).unwrap();
        assert!((p - 1.5).abs() < 1e-9, "{p}");
        let ex = richardson_scalar(f[1], f[2], hs[1], hs[2], p);
        assert!((ex - 2.0).abs() < 1e-9);
        // Oscillating or stagnant sequences have no order.
        assert!(observed_order_scalar(hs, [1.0, 1.1, 1.0]).is_none());
        assert!(observed_order_scalar(hs, [1.0, 1.0, 1.0]).is_none());
    }
}
