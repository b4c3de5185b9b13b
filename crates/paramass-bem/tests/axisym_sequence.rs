//! Inflation sequences: finite-difference derivatives against their exact error terms.

use paramass_bem::axisym::{inflation_sequence, AxisymError, AxisymOptions, Meridian, Spacing};
use std::f64::consts::PI;

/// Spheres of radius `a(t) = 1 + t` (closed solver). Every frame has the same relative
/// discretisation error `eps` (same element count, similar shapes), so `lambda11(t) = c (1 + t)^3`
/// with `c = (1 + eps) (2/3) pi` exactly; a cubic has `f''' = 6c`, and the three-point formulas
/// have the exact errors `h1 h2 f'''/6` (interior), `-h1 (h1 + h2) f'''/6` (ends).
#[test]
fn sphere_growth_derivatives_have_the_predicted_error() {
    let times = [0.0, 0.1, 0.25, 0.3, 0.5];
    let frames: Vec<(f64, Meridian)> = times
        .iter()
        .map(|&t| (t, Meridian::sphere(1.0 + t, 24).unwrap()))
        .collect();
    let s = inflation_sequence(&frames, &AxisymOptions::default()).unwrap();
    let c = s[0].added_mass.l11; // (1 + eps) (2/3) pi, since a(0) = 1
    assert!((c / (2.0 / 3.0 * PI) - 1.0).abs() < 3e-3);
    for (i, smp) in s.iter().enumerate() {
        let t = smp.time;
        let exact = 3.0 * c * (1.0 + t).powi(2);
        let expected_err = if i == 0 {
            let (h1, h2) = (times[1] - times[0], times[2] - times[1]);
            -c * h1 * (h1 + h2)
        } else if i == times.len() - 1 {
            let n = times.len();
            let (h1, h2) = (times[n - 1] - times[n - 2], times[n - 2] - times[n - 3]);
            -c * h1 * (h1 + h2)
        } else {
            c * (times[i] - times[i - 1]) * (times[i + 1] - times[i])
        };
        let err = smp.d_l11 - exact;
        assert!(
            (err - expected_err).abs() < 1e-9 * exact,
            "frame {i}: {err} vs {expected_err}"
        );
        assert_eq!(smp.derivative.get(1, 1), smp.d_l11);
        assert_eq!(smp.derivative.get(3, 3), smp.d_l22);
        // A sphere about its centre: no rotational added mass at any instant.
        assert!(smp.d_l55.abs() < 1e-4 * c);
    }
}

/// Opening caps: the derivative is second-order accurate (halving the step quarters the error).
#[test]
fn cap_sequence_is_second_order() {
    let shape = |t: f64| Meridian::spherical_cap(1.0, 0.6 + t, 0.0, 24, Spacing::EDGE).unwrap();
    let deriv = |h: f64| {
        let frames: Vec<(f64, Meridian)> = [-h, 0.0, h].iter().map(|&t| (t, shape(t))).collect();
        inflation_sequence(&frames, &AxisymOptions::default()).unwrap()[1].d_l11
    };
    let (d1, d2, d3) = (deriv(0.04), deriv(0.02), deriv(0.01));
    let p = paramass_bem::convergence::observed_order_scalar([0.04, 0.02, 0.01], [d1, d2, d3])
        .unwrap_or(f64::NAN);
    assert!((p - 2.0).abs() < 0.2, "{p}");
    assert!(d3 > 0.0, "a deepening cap gains axial added mass");
}

#[test]
fn sequence_input_errors() {
    let m = Meridian::sphere(1.0, 8).unwrap();
    let o = AxisymOptions::default();
    assert_eq!(
        inflation_sequence(&[(0.0, m.clone())], &o).unwrap_err(),
        AxisymError::TooFewFrames { found: 1 }
    );
    assert_eq!(
        inflation_sequence(&[(0.0, m.clone()), (0.0, m.clone())], &o).unwrap_err(),
        AxisymError::TimesNotIncreasing { index: 1 }
    );
    let two = inflation_sequence(
        &[(0.0, m.clone()), (2.0, Meridian::sphere(2.0, 8).unwrap())],
        &o,
    )
    .unwrap();
    assert_eq!(two[0].d_l11, two[1].d_l11);
}
