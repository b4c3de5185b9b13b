//! Axisymmetric fast path: ring-element boundary-element methods for bodies and thin shells of
//! revolution about the x axis, with azimuthal Fourier modes `m = 0` and `m = 1`.
//!
//! # Geometry and modes
//! A [`Meridian`] is a polyline of nodes `(x, r)`, `r >= 0`; each element sweeps a truncated cone.
//! Axial translation (mode 1, surge) excites the azimuthal mode `m = 0`, `phi = phi_0(s)`;
//! lateral translation along y (mode 2) and rotation about z (mode 6) excite `m = 1`,
//! `phi = phi_1(s) cos(theta)` with `y = r cos(theta)`. With the meridian normal `(n_x, n_r)`
//! the Neumann data are `n_x` (mode 1), `n_r` (mode 2) and `(x - x_ref) n_r - r n_x` (mode 6,
//! the z component of `(p - p_ref) x n`). Over the azimuth,
//! `lambda11 = -rho 2pi int phi_0 n_x r ds`, `lambda22 = -rho pi int phi_1^(2) n_r r ds`,
//! `lambda66 = -rho pi int phi_1^(6) g_6 r ds`, `lambda26 = -rho pi int phi_1^(6) n_r r ds`,
//! and by symmetry `lambda33 = lambda22`, `lambda55 = lambda66`, `lambda35 = -lambda26`
//! (docs/physics.md section 1). Results are about the point `(reference_x, 0, 0)`.
//!
//! # Formulations
//! - [`solve_closed`]: closed bodies, direct (Green's identity) formulation for the exterior
//!   potential, `phi/2 - int phi dG/dn' dS' = -int G dphi/dn' dS'`, `G = 1/(4 pi R)`, `n` out of
//!   the body; piecewise-constant potential, collocation at element midpoints
//!   (Hess & Smith 1967 for the method; the ring kernels in [`ring`]). Second order.
//! - [`solve_sheet`]: zero-thickness open shells (and, as a cross-check, closed ones: then the
//!   result is exterior plus interior fluid). Doublet sheet of jump `mu = phi+ - phi-`, Neumann
//!   condition on the sheet, `mu = 0` at free edges; the hypersingular operator in its regularised
//!   (Maue / Nedelec) Galerkin form
//!   `<W mu, v> = (1/4pi) int int curl_S mu(y) . curl_S v(x) / |x - y| dS_y dS_x`
//!   (Nedelec 1982; Steinbach, *Numerical Approximation Methods for Elliptic Boundary Value
//!   Problems*, 2008, thm. 6.17; Kress, *Linear Integral Equations*, 3rd ed., sec. 7), valid on an
//!   open surface when `mu` vanishes on its edge; only tangential derivatives of `mu` and the weakly
//!   (logarithmically) singular ring kernels appear. Piecewise-linear `mu`, symmetric Galerkin.
//!   The added mass is the energy `rho <W mu, mu>`, which converges at twice the energy-norm rate.
//!   Use [`Spacing::EDGE`] (power grading, exponent 4) so that the square-root edge behaviour
//!   is resolved; elements are parabolic through the meridian's midpoints when it has them
//!   (generators, [`Meridian::with_midpoints`], [`Meridian::with_interpolated_midpoints`]), which
//!   makes curved shells converge at third order (second with straight elements).
//! - [`solve`]: dispatches by [`MeridianKind`].
//! - [`inflation_sequence`]: a time series of shapes with central-difference time derivatives.
//! - [`solve_extrapolated`]: Richardson extrapolation from two resolutions of a generator.
//!
//! # Example
//! ```
//! use paramass_bem::axisym::{solve, AxisymOptions, Meridian, Spacing};
//! use std::f64::consts::PI;
//! // Hemispherical shell of radius 2 m in air (rim in x = 0), about its apex at x = 2.
//! let shell = Meridian::spherical_cap(2.0, PI / 2.0, 0.0, 32, Spacing::EDGE).unwrap();
//! let opts = AxisymOptions { density: 1.225, reference_x: 2.0 };
//! let r = solve(&shell, &opts).unwrap();
//! let a3 = 1.225 * 8.0;
//! assert!((r.l11 / a3 - (PI + 4.0 / 3.0)).abs() < 1e-3);
//! assert_eq!(r.matrix.get(3, 3), r.l22);
//! ```

mod closed;
pub mod meridian;
pub mod numerics;
pub mod ring;
mod sequence;
mod sheet;

pub use closed::solve_closed;
pub use meridian::{CapGeometry, Coordinate, Meridian, MeridianKind, Spacing};
pub use sequence::{inflation_sequence, SequenceSample};
pub use sheet::solve_sheet;

use crate::added_mass::AddedMass;
use serde::{Deserialize, Serialize};

/// Errors of the axisymmetric module (invalid meridians, parameters, or a failed solve).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AxisymError {
    /// Fewer than 2 nodes.
    #[error("a meridian needs at least 2 points, found {found}")]
    TooFewPoints { found: usize },
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite { index: usize },
    /// A radius below zero.
    #[error("point {index} has a negative radius {r}")]
    NegativeRadius { index: usize, r: f64 },
    /// Two consecutive nodes coincide.
    #[error("element {index} (points {index} and {}) has zero length", index + 1)]
    ZeroLengthElement { index: usize },
    /// An element lies on the axis (it sweeps no surface).
    #[error("element {index} lies on the axis (both of its points have r = 0)")]
    ElementOnAxis { index: usize },
    /// An interior node lies on the axis (the surface would be pinched there).
    #[error("interior point {index} lies on the axis (r = 0); only end points may")]
    InteriorPointOnAxis { index: usize },
    /// Two non-adjacent elements touch or cross.
    #[error("the meridian intersects itself: elements {first} and {second} touch or cross")]
    SelfIntersection { first: usize, second: usize },
    /// A coordinate required to be monotonic is not.
    #[error("coordinate {coordinate} is not strictly monotonic at point {index}")]
    NotMonotonic {
        coordinate: &'static str,
        index: usize,
    },
    /// A generator or solver parameter is out of range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// The vent does not fit inside the canopy.
    #[error("vent radius {vent_radius} must be smaller than {limit}")]
    VentTooLarge { vent_radius: f64, limit: f64 },
    /// An unreadable CSV line.
    #[error("CSV line {line}: {message}")]
    Csv { line: usize, message: String },
    /// The closed-body solver was given an open meridian.
    #[error("the closed-body formulation needs a closed meridian (both ends on the axis)")]
    NotClosed,
    /// The boundary-element matrix is numerically singular.
    #[error("the boundary-element system for mode m = {mode} is singular")]
    Singular { mode: usize },
    /// Inflation-sequence times must increase strictly.
    #[error("sequence times must increase strictly (frame {index})")]
    TimesNotIncreasing { index: usize },
    /// An inflation sequence needs at least two frames.
    #[error("an inflation sequence needs at least 2 frames, found {found}")]
    TooFewFrames { found: usize },
}

/// Which formulation produced a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Formulation {
    /// Direct formulation for a closed body (exterior fluid only).
    ClosedDirect,
    /// Doublet sheet (open shell; for a closed meridian: exterior plus interior fluid).
    DoubletSheet,
}

/// Solver options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisymOptions {
    /// Fluid density, kg/m^3.
    pub density: f64,
    /// Reference point `(reference_x, 0, 0)` on the axis for the rotational entries, m.
    pub reference_x: f64,
}

impl Default for AxisymOptions {
    fn default() -> Self {
        AxisymOptions {
            density: 1.0,
            reference_x: 0.0,
        }
    }
}

impl AxisymOptions {
    fn validate(&self) -> Result<(), AxisymError> {
        if !(self.density > 0.0 && self.density.is_finite()) {
            return Err(AxisymError::InvalidParameter {
                name: "density",
                value: self.density,
                reason: "must be positive and finite",
            });
        }
        if !self.reference_x.is_finite() {
            return Err(AxisymError::InvalidParameter {
                name: "reference_x",
                value: self.reference_x,
                reason: "must be finite",
            });
        }
        Ok(())
    }
}

/// Added mass of a body or shell of revolution (symmetry axis x) about `(reference_x, 0, 0)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisymAddedMass {
    /// Axial translation, kg.
    pub l11: f64,
    /// Lateral translation (`= lambda33`), kg.
    pub l22: f64,
    /// Rotation about a diameter through the reference point (`= lambda66`), kg m^2.
    pub l55: f64,
    /// Sway-yaw coupling `lambda26` (`= -lambda35`), kg m, from the yaw potential and the sway
    /// normal.
    pub l26: f64,
    /// The transposed coupling `lambda62` from the sway potential and the yaw normal data. Equal to
    /// `l26` for the exact solution; their difference is a discretisation-error indicator
    /// (exactly symmetric for the Galerkin sheet solver).
    pub l62: f64,
    /// The 6x6 matrix `AddedMass::body_of_revolution(l11, l22, l55, l26)`.
    pub matrix: AddedMass,
    /// Formulation used.
    pub formulation: Formulation,
    /// Number of meridian elements.
    pub elements: usize,
    /// The reference point's axial coordinate, m.
    pub reference_x: f64,
}

impl AxisymAddedMass {
    fn new(
        l: [f64; 5],
        formulation: Formulation,
        elements: usize,
        reference_x: f64,
    ) -> AxisymAddedMass {
        let [l11, l22, l55, l26, l62] = l;
        AxisymAddedMass {
            l11,
            l22,
            l55,
            l26,
            l62,
            matrix: AddedMass::body_of_revolution(l11, l22, l55, l26),
            formulation,
            elements,
            reference_x,
        }
    }
}

/// Solves with the formulation that fits the meridian: [`solve_closed`] for a closed body,
/// [`solve_sheet`] for an open shell.
pub fn solve(meridian: &Meridian, options: &AxisymOptions) -> Result<AxisymAddedMass, AxisymError> {
    match meridian.kind() {
        MeridianKind::Closed => solve_closed(meridian, options),
        MeridianKind::Open => solve_sheet(meridian, options),
    }
}

/// Straight element geometry: end points, length, unit tangent `t` and normal `n = (-t_r, t_x)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Element {
    pub xa: f64,
    pub ra: f64,
    pub xb: f64,
    pub rb: f64,
    pub len: f64,
    pub tx: f64,
    pub tr: f64,
    pub nx: f64,
    pub nr: f64,
}

impl Element {
    pub fn at(&self, u: f64) -> (f64, f64) {
        (
            self.xa + u * (self.xb - self.xa),
            self.ra + u * (self.rb - self.ra),
        )
    }

    /// Parameter of the closest point to `(x, r)` and the distance to it.
    pub fn project(&self, x: f64, r: f64) -> (f64, f64) {
        let u = (((x - self.xa) * self.tx + (r - self.ra) * self.tr) / self.len).clamp(0.0, 1.0);
        let (px, pr) = self.at(u);
        (u, (x - px).hypot(r - pr))
    }

    /// Minimum distance between two (non-crossing) elements.
    pub fn distance(&self, other: &Element) -> f64 {
        let d1 = other.project(self.xa, self.ra).1;
        let d2 = other.project(self.xb, self.rb).1;
        let d3 = self.project(other.xa, other.ra).1;
        let d4 = self.project(other.xb, other.rb).1;
        d1.min(d2).min(d3).min(d4)
    }
}

pub(crate) fn elements_of(m: &Meridian) -> Vec<Element> {
    let (x, r) = (m.xs(), m.rs());
    (0..m.elements())
        .map(|i| {
            let (dx, dr) = (x[i + 1] - x[i], r[i + 1] - r[i]);
            let len = dx.hypot(dr);
            let (tx, tr) = (dx / len, dr / len);
            Element {
                xa: x[i],
                ra: r[i],
                xb: x[i + 1],
                rb: r[i + 1],
                len,
                tx,
                tr,
                nx: -tr,
                nr: tx,
            }
        })
        .collect()
}

/// A Richardson-extrapolated result from two meshes of a shape generator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extrapolated {
    /// The extrapolated added mass `fine + (fine - coarse) / (2^p - 1)`, entry by entry.
    pub estimate: AxisymAddedMass,
    /// The solution on `n` elements.
    pub coarse: AxisymAddedMass,
    /// The solution on `2n` elements.
    pub fine: AxisymAddedMass,
    /// `max |estimate - fine| / |fine|` over `l11`, `l22` and `l55` (entries of zero value are
    /// skipped): an error estimate of `fine`, and a conservative one of `estimate`.
    pub fine_error_estimate: f64,
}

/// Solves the shape `make(n)` and `make(2 n)` and extrapolates assuming error `C h^p`
/// (Richardson 1911; e.g. Roache, *Verification and Validation in Computational Science and
/// Engineering*, 1998, ch. 5). Measured orders (`tests/axisym_*.rs`): closed-body solver 2
/// (midpoint collocation); doublet sheet 3 with curved elements (generators, or
/// [`Meridian::with_midpoints`]) and [`Spacing::Graded`] of exponent 4, 2 with straight elements
/// or [`Spacing::Cosine`]. The generator must place nodes on the exact shape.
///
/// # Errors
/// Those of `make` and [`solve`]; [`AxisymError::InvalidParameter`] for `n < 2` or `p <= 0`.
pub fn solve_extrapolated<F>(
    make: F,
    n: usize,
    order: f64,
    options: &AxisymOptions,
) -> Result<Extrapolated, AxisymError>
where
    F: Fn(usize) -> Result<Meridian, AxisymError>,
{
    if n < 2 {
        return Err(AxisymError::InvalidParameter {
            name: "elements",
            value: n as f64,
            reason: "must be at least 2",
        });
    }
    if !(order > 0.0 && order.is_finite()) {
        return Err(AxisymError::InvalidParameter {
            name: "order",
            value: order,
            reason: "must be positive",
        });
    }
    let coarse = solve(&make(n)?, options)?;
    let fine = solve(&make(2 * n)?, options)?;
    let f = 1.0 / (2f64.powf(order) - 1.0);
    let ex = |c: f64, v: f64| v + (v - c) * f;
    let l = [
        ex(coarse.l11, fine.l11),
        ex(coarse.l22, fine.l22),
        ex(coarse.l55, fine.l55),
        ex(coarse.l26, fine.l26),
        ex(coarse.l62, fine.l62),
    ];
    let mut err = 0.0_f64;
    for (e, v) in [(l[0], fine.l11), (l[1], fine.l22), (l[2], fine.l55)] {
        if v != 0.0 {
            err = err.max(((e - v) / v).abs());
        }
    }
    Ok(Extrapolated {
        estimate: AxisymAddedMass::new(l, fine.formulation, fine.elements, fine.reference_x),
        coarse,
        fine,
        fine_error_estimate: err,
    })
}
