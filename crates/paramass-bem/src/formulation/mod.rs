//! Closed-body boundary-element formulations for the six rigid-body radiation potentials in an
//! unbounded ideal fluid, and the added-mass matrix they give.
//!
//! Boundary condition for unit motion in mode `j` (docs/physics.md section 3):
//! `d phi_j / dn = n_j` (`j = 1..3`), `((x - x_ref) x n)_{j-3}` (`j = 4..6`), `n` the unit normal
//! out of the body into the fluid, `phi_j -> 0` at infinity. Evaluated at panel centroids
//! (constant-strength panels, collocation at centroids).
//!
//! * **Direct** ([`Formulation::Direct`], default): Green's third identity for the exterior
//!   domain with `G = -1/(4 pi r)`, at a surface point,
//!   `1/2 phi(x) + integral phi dG/dn_y dS = integral G dphi/dn dS`
//!   (Newman 1977, *Marine Hydrodynamics*, sec. 4.17 with the fluid outside; Katz & Plotkin 2001,
//!   sec. 9.1), discretised as `c_i phi_i + sum_{j != i} D_ij phi_j = sum_j S_ij (dphi/dn)_j`.
//!   The free term is taken from the discrete Gauss identity, `c_i = 1 - sum_{j != i} D_ij`
//!   (for a closed surface and a point on it the double layer of unit strength from the inside
//!   equals 1/2 and `c_i = 1/2` exactly when every `D_ij` is exact; the identity form absorbs
//!   the far-field quadrature error of each row: "rigid-mode" trick, e.g. Rizzo & Shippy 1968).
//!   The unknown is the potential itself; converges at about second order on smooth bodies.
//! * **Source** ([`Formulation::Source`]): paper eq. 5, `phi(x) = sum_k q_k integral_k G dS`,
//!   Neumann condition `1/2 q_i + sum_{k != i} q_k n_i . grad S_k(x_i) = (dphi/dn)_i` (Hess & Smith
//!   1967, eq. 3.5 with our sign of `G`), then `phi_i = sum_k S_ik q_k`. About first order.
//!
//! Added mass (docs/physics.md section 3): `lambda_ij = -rho integral phi_j n_i dS
//! = -rho sum_k phi_j(k) n_i(k) A_k`, with the generalised normal `n_i` at the centroid.
//! The exact matrix is symmetric; [`crate::AddedMass::check`] reports the asymmetry of the
//! numerical one as an error indicator.

pub mod cyclic;
pub mod defect;
pub mod facet;

use crate::kernel::{self, FarField, FarTable, KPanel};
use crate::mesh::{Mesh, MeshError};
use crate::solve::{self, GmresOptions, SolveError, SolverChoice, SolverUsed};
use crate::AddedMass;
use faer::Mat;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The boundary-integral formulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// Green's identity, potential as unknown (default).
    Direct,
    /// Source distribution (paper eq. 5).
    Source,
}

impl Formulation {
    /// The name used in reports: `closed-direct` or `closed-source`.
    pub fn label(self) -> &'static str {
        match self {
            Formulation::Direct => "closed-direct",
            Formulation::Source => "closed-source",
        }
    }
}

/// Progress callback: `(rows done, total rows)`, called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Options of [`solve_closed`].
#[derive(Clone, Copy)]
pub struct Options<'a> {
    /// Formulation.
    pub formulation: Formulation,
    /// Solver choice.
    pub solver: SolverChoice,
    /// Fluid density, kg/m^3 (must be positive and finite).
    pub rho: f64,
    /// Reference point of the rotational modes and of the matrix, m.
    pub reference_point: DVec3,
    /// Near/far-field switch.
    pub far_field: FarField,
    /// GMRES settings.
    pub gmres: GmresOptions,
    /// Memory limit in bytes; `None`: [`crate::solve::memory_budget`] (host, RLIMIT_AS, cgroup).
    pub memory_limit: Option<u64>,
    /// Optional progress callback for the assembly.
    pub progress: Option<Progress<'a>>,
    /// Apply the correction towards the smooth surface through the vertices ([`defect`]) to the
    /// direct formulation (default `true`); `false` gives the plain constant-panel result.
    pub corrections: bool,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Options {
            formulation: Formulation::Direct,
            solver: SolverChoice::Auto,
            rho: 1.0,
            reference_point: DVec3::ZERO,
            far_field: FarField::default(),
            gmres: GmresOptions::default(),
            memory_limit: None,
            progress: None,
            corrections: true,
        }
    }
}

impl std::fmt::Debug for Options<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("formulation", &self.formulation)
            .field("solver", &self.solver)
            .field("rho", &self.rho)
            .field("reference_point", &self.reference_point)
            .field("far_field", &self.far_field)
            .field("gmres", &self.gmres)
            .field("memory_limit", &self.memory_limit)
            .field("progress", &self.progress.is_some())
            .field("corrections", &self.corrections)
            .finish()
    }
}

/// Errors of the closed-body solver.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum BemError {
    /// The mesh is not acceptable for a closed-body solver.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A linear-solver failure (memory refusal, no convergence, singular).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// An invalid option value.
    #[error("invalid option: {0}")]
    Invalid(String),
    /// The axisymmetric path refused the profile or failed.
    #[error(transparent)]
    Axisym(#[from] crate::axisym::AxisymError),
    /// A result entry is not finite (an overflow: check the density, the reference point and
    /// the mesh's units).
    #[error("the added-mass entry lambda{row}{col} is not finite: check the density, the reference point and the mesh's units")]
    NonFinite {
        /// Row, 1-based.
        row: usize,
        /// Column, 1-based.
        col: usize,
    },
}

/// Result of [`solve_closed`].
#[derive(Debug, Clone)]
pub struct Solution {
    /// The 6x6 added-mass matrix about `reference_point` (not symmetrised).
    pub added_mass: AddedMass,
    /// Reference point, m.
    pub reference_point: DVec3,
    /// Fluid density, kg/m^3.
    pub rho: f64,
    /// Formulation used.
    pub formulation: Formulation,
    /// Solver used.
    pub solver: SolverUsed,
    /// GMRES iterations (0 for LU).
    pub iterations: usize,
    /// Potential of each mode at each panel centroid, m^2/s per unit velocity.
    pub potential: Vec<[f64; 6]>,
    /// Prescribed normal velocity (generalised normal) of each mode at each centroid.
    pub normal_velocity: Vec<[f64; 6]>,
    /// Source strengths (source formulation only).
    pub source_strength: Option<Vec<[f64; 6]>>,
    /// Assembly time, s.
    pub assembly_time_s: f64,
    /// Solve time (factorisation or iterations, and for the source formulation the potential
    /// evaluation), s.
    pub solve_time_s: f64,
    /// Estimated peak memory, bytes.
    pub memory_bytes: u64,
    /// The corrections included in `added_mass` (direct formulation with
    /// [`Options::corrections`]), else `None`.
    pub corrections: Option<Corrections>,
}

/// The correction of the direct formulation's matrix towards the smooth surface through the
/// vertices ([`defect`]), in two parts, each the change it made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corrections {
    /// The plain constant-panel matrix (centroid values, midpoint rule).
    pub uncorrected: [[f64; 6]; 6],
    /// Change by the defect correction of the potentials and the quadratic integration on the
    /// flat panels ([`defect::added_mass_smooth`], first part): the potential's discretisation
    /// error and the faceting's effect on the potential.
    pub discretisation: [[f64; 6]; 6],
    /// Change from integrating over the lifted panels instead of the flat ones: the flux out of
    /// the gap volumes ([`defect::added_mass_smooth`], second part).
    pub faceting: [[f64; 6]; 6],
    /// Volume between the panels and the smooth surface, m^3.
    pub gap_volume: f64,
    /// [`facet::FacetingMeasures::unsigned_gap_volume`] over the panels' enclosed volume: the
    /// mesh's faceting as a share of the body (`h^2`-small; 0 on a flat-faced body).
    pub gap_fraction: f64,
    /// [`facet::FacetingMeasures::max_turn`].
    pub max_turn: (f64, usize),
    /// [`facet::FacetingMeasures::crease_fraction`].
    pub crease_fraction: [f64; 6],
    /// [`facet::FacetingMeasures::crease_edges`].
    pub crease_edges: usize,
}

/// The largest edge turning angle ([`facet::FacetingMeasures::max_turn`], degrees) of the
/// meshes [`error_estimate`] was measured on; beyond it the solution warns.
pub const SURVEYED_MAX_TURN_DEG: f64 = 26.0;

/// Floor of [`error_estimate`] (relative).
pub const ESTIMATE_FLOOR: f64 = 1e-4;
/// Share of the mesh's gap fraction ([`Corrections::gap_fraction`]) taken as what the
/// correction leaves in [`error_estimate`].
pub const ESTIMATE_GAP_SHARE: f64 = 0.2;

/// Share of the crease fraction ([`facet::FacetingMeasures::crease_fraction`]) taken as the
/// error of the panels along sharp convex edges in [`error_estimate`].
pub const ESTIMATE_CREASE_SHARE: f64 = 0.3;

/// Relative error estimate of each diagonal entry of the corrected direct-method matrix `m`,
/// from the mesh's gap fraction `gap` ([`Corrections::gap_fraction`]) and the crease fraction
/// `crease`: `e_j = ESTIMATE_FLOOR + ESTIMATE_GAP_SHARE gap + ESTIMATE_CREASE_SHARE crease_j`.
///
/// * What the correction towards the smooth surface ([`defect`]) leaves converges faster than
///   `h^2` (order 2.5-4 measured on spheroids, `tests/closed_accuracy.rs`) and is largest
///   where the panels follow the curvature coarsely (a 2:1 oblate spheroid's rim at 1152
///   panels: 0.27 % in roll). It is bounded by a share of the gap fraction (the volume between
///   the panels and the smooth surface over the body's volume, about `h^2 kappa^2`, the same
///   for every entry), which makes the estimate conservative on fine meshes (the spheres' true
///   errors, 2e-6 to 8e-5, are at its floor). A share of the entry's own correction (the
///   estimate's form until 2026-12-16, for the earlier corrections) no longer helps: with it
///   the smallest covering share is 0.
/// * Creases, for bodies with sharp convex edges (a box, a flat-ended cylinder), where the flow
///   is singular and the constant panels' error falls only like `h^1.2`; the correction does
///   not see it (a flat-faced body has no lift). Its share was set on a 2:1:1 box at 160-2560
///   panels against the value extrapolated from 2560, 5760 and 10 240 panels (errors 1.2-27 %,
///   largest for the roll about the long axis; 0.3 covers all 18 entries, up to 6.8x over; a
///   box has no gap), so it is a rough bound; it is computed about the solve's centre (the
///   bounding box's), not the reference point.
///
/// The floor and the gap share were **chosen on the calibration set** of
/// `tests/closed_accuracy.rs` (spheres, ellipsoids 3:2:1, prolate and oblate 2:1 and a 4:1
/// prolate; latitude-longitude quads, their split triangles, icosahedral and jittered icosahedral
/// triangles; 512-3968 panels, the unwarned meshes): the floor lowered to 0.01 % (the spheres'
/// errors are below it), the smallest share covering at least 97 % there (0.16) rounded up to 0.2.
/// Measured 2026-12-16: calibration set 101 of 103 covered (98.1 %), largest over-estimate where
/// the true error is above 0.05 % 3.7x (the icosahedral 2:1 prolate spheroid's surge at 1280
/// panels); the misses are lambda44 and lambda55 of the 2:1 oblate latitude-longitude spheroid
/// at 1152 panels (0.27 % true, 0.19 % estimated). On the **validation set**, not used to choose
/// them (cube-spheres, other resolutions and ratios, more strongly jittered triangles): 69 of 69,
/// largest 3.0x (the split-triangle 2:1 prolate spheroid's lambda55 at 800 panels); one mesh
/// warned (panels meeting at more than 30 degrees). Meshes whose edges turn through more than
/// [`SURVEYED_MAX_TURN_DEG`] (the two 4:1 latitude-longitude prolate spheroids) are warned and
/// left out. An entry that vanishes gets 0: a translational one below `1e-5` of the largest
/// translational entry, a rotational one below `1e-5 L^2` of it, `L = sqrt(area / 4 pi)`
/// (`length_m`) the body's size (a sphere's rotations, a spheroid's roll).
pub fn error_estimate(m: &[[f64; 6]; 6], gap: f64, crease: &[f64; 6], length_m: f64) -> [f64; 6] {
    let big = (0..3).fold(0.0f64, |a, i| a.max(m[i][i].abs()));
    std::array::from_fn(|i| {
        let v = m[i][i].abs();
        let scale = if i < 3 { 1.0 } else { length_m * length_m };
        if v <= 1e-5 * big * scale || v == 0.0 || !v.is_finite() {
            return 0.0;
        }
        ESTIMATE_FLOOR + ESTIMATE_GAP_SHARE * gap.abs() + ESTIMATE_CREASE_SHARE * crease[i]
    })
}

/// Generalised normals `(n, (c - x_ref) x n)` at each centroid.
pub fn generalized_normals(mesh: &Mesh, x_ref: DVec3) -> Vec<[f64; 6]> {
    mesh.panels
        .iter()
        .map(|p| {
            let n = p.normal;
            let rn = (p.centroid - x_ref).cross(n);
            [n.x, n.y, n.z, rn.x, rn.y, rn.z]
        })
        .collect()
}

/// `lambda_ij = -rho sum_k phi_j(k) n_i(k) A_k` (docs/physics.md section 3).
pub fn added_mass_from_potential(
    mesh: &Mesh,
    normals: &[[f64; 6]],
    potential: &[[f64; 6]],
    rho: f64,
) -> AddedMass {
    let mut m = [[0.0; 6]; 6];
    for ((p, n), phi) in mesh.panels.iter().zip(normals).zip(potential) {
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v -= rho * phi[j] * n[i] * p.area;
            }
        }
    }
    AddedMass::from_matrix(m)
}

/// Which solver and how much memory `solve_closed` would use for `n` panels.
pub fn plan(n: usize, opts: &Options) -> (SolverUsed, u64) {
    let used = opts.solver.resolve(n);
    (used, solve::memory_estimate(n, 6, used, &opts.gmres))
}

fn report_progress(progress: Option<Progress>, done: &AtomicUsize, n: usize) {
    if let Some(cb) = progress {
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        let step = (n / 100).max(1);
        if d.is_multiple_of(step) || d == n {
            cb(d, n);
        }
    }
}

/// Solves the six radiation problems of a closed body and returns its added-mass matrix.
///
/// The mesh is validated first ([`Mesh::validate_closed`]): empty, open, non-manifold,
/// inconsistently oriented or inverted meshes and degenerate or duplicate panels are errors
/// (nothing is reoriented here). Then the memory estimate is checked against
/// `opts.memory_limit` (or `MemAvailable`).
/// The density (positive, finite) and the reference point (finite) of `opts`, or the error
/// naming the bad one.
pub(crate) fn check_density_and_point(opts: &Options) -> Result<(), BemError> {
    if !(opts.rho > 0.0 && opts.rho.is_finite()) {
        return Err(BemError::Invalid(format!(
            "density must be positive and finite, got {}",
            opts.rho
        )));
    }
    if !opts.reference_point.is_finite() {
        return Err(BemError::Invalid("reference point is not finite".into()));
    }
    Ok(())
}

pub fn solve_closed(mesh: &Mesh, opts: &Options) -> Result<Solution, BemError> {
    check_density_and_point(opts)?;
    mesh.validate_closed()?;
    let n = mesh.len();
    let (used, need) = plan(n, opts);
    solve::check_memory(
        &format!("the {n} x {n} dense system ({used:?})"),
        need,
        opts.memory_limit,
    )?;

    let kp = KPanel::all(mesh);
    let ff = opts.far_field;
    let table = FarTable::new(&kp, &ff);
    let normals = generalized_normals(mesh, opts.reference_point);
    let nm: [Vec<f64>; 6] = std::array::from_fn(|m| normals.iter().map(|v| v[m]).collect());
    let t0 = Instant::now();
    let (a, rhs) = match opts.formulation {
        Formulation::Direct => assemble_direct(&kp, &table, &nm, &ff, opts.progress),
        Formulation::Source => assemble_rows(n, opts.progress, |i, row| {
            source_row(i, &kp, &table, &ff, row);
            normals[i]
        }),
    };
    let assembly_time_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let bmat = Mat::from_fn(n, 6, |i, j| rhs[i][j]);
    drop(rhs);
    let correct = opts.corrections && opts.formulation == Formulation::Direct;
    let to_rows = |x: &Mat<f64>| -> Vec<[f64; 6]> {
        (0..n).map(|i| std::array::from_fn(|j| x[(i, j)])).collect()
    };
    // The right-hand side of the defect correction of the potentials `x` ([`defect`]).
    let defect_rhs = |x: &Mat<f64>| -> Mat<f64> {
        let r = defect::defect(mesh, &to_rows(x), opts.reference_point, &opts.far_field);
        Mat::from_fn(n, 6, |i, j| -r[i][j])
    };
    let mut correction = None;
    let (x, iterations) = match used {
        SolverUsed::Lu => {
            let lu = solve::DenseLu::factor(a, n);
            let x = lu.solve(&bmat)?;
            if correct {
                correction = Some(lu.solve(&defect_rhs(&x))?);
            }
            (x, 0)
        }
        SolverUsed::Gmres => {
            let res = solve::gmres(&a, n, &bmat, &opts.gmres)?;
            let mut its = res.iterations;
            if correct {
                // The correction is about 1e-3 of the potential: a relative tolerance of 1e-6
                // on it is below the main solve's 1e-9 on the potential.
                let g = GmresOptions {
                    tol: opts.gmres.tol.max(1e-6),
                    ..opts.gmres
                };
                let d = solve::gmres(&a, n, &defect_rhs(&res.x), &g)?;
                its += d.iterations;
                correction = Some(d.x);
            }
            drop(a);
            (res.x, its)
        }
    };
    let unknowns: Vec<[f64; 6]> = to_rows(&x);
    let (potential, source_strength) = match opts.formulation {
        Formulation::Direct => (unknowns, None),
        Formulation::Source => {
            let qm: [Vec<f64>; 6] =
                std::array::from_fn(|m| unknowns.iter().map(|v| v[m]).collect());
            let phi: Vec<[f64; 6]> = (0..n)
                .into_par_iter()
                .map(|i| source_potential_row(i, &kp, &table, &qm, &ff))
                .collect();
            (phi, Some(unknowns))
        }
    };
    // Direct formulation: `potential` holds the unknowns themselves.
    let correction = correction.map(|d| to_rows(&d));
    let (added_mass, potential, corrections) = finish_direct(
        mesh,
        &normals,
        potential,
        correction.as_deref(),
        opts.rho,
        opts.reference_point,
    );
    let solve_time_s = t1.elapsed().as_secs_f64();
    Ok(Solution {
        added_mass,
        reference_point: opts.reference_point,
        rho: opts.rho,
        formulation: opts.formulation,
        solver: used,
        iterations,
        potential,
        normal_velocity: normals,
        source_strength,
        assembly_time_s,
        solve_time_s,
        memory_bytes: need,
        corrections,
    })
}

/// The added mass of the direct method from the potentials `potential` about `x_ref`
/// (`normals` the generalised normals about it), plain when `correction` is `None`, else with
/// the defect correction `correction` added to the potentials and the added mass taken over the
/// smooth surface, [`defect::added_mass_smooth`] (module docs of [`defect`]), with the mesh's
/// [`facet::faceting_measures`] for the estimate. Returns the matrix, the potentials it used and
/// the corrections' report. All terms are `O(n)` (per-panel stencils).
pub(crate) fn finish_direct(
    mesh: &Mesh,
    normals: &[[f64; 6]],
    potential: Vec<[f64; 6]>,
    correction: Option<&[[f64; 6]]>,
    rho: f64,
    x_ref: DVec3,
) -> (AddedMass, Vec<[f64; 6]>, Option<Corrections>) {
    let plain = added_mass_from_potential(mesh, normals, &potential, rho);
    let Some(dphi) = correction else {
        return (plain, potential, None);
    };
    let phi: Vec<[f64; 6]> = potential
        .iter()
        .zip(dphi)
        .map(|(p, d)| std::array::from_fn(|m| p[m] + d[m]))
        .collect();
    let sagittas = facet::panel_sagittas(mesh);
    let (disc, gap) = defect::added_mass_smooth(mesh, &phi, rho, x_ref, &sagittas);
    let f = facet::faceting_measures(mesh, &phi, x_ref, &sagittas);
    let total: [[f64; 6]; 6] =
        std::array::from_fn(|i| std::array::from_fn(|j| disc[i][j] + gap[i][j]));
    let c = Corrections {
        uncorrected: plain.m,
        discretisation: std::array::from_fn(|i| {
            std::array::from_fn(|j| disc[i][j] - plain.m[i][j])
        }),
        faceting: gap,
        gap_volume: f.gap_volume,
        gap_fraction: f.unsigned_gap_volume / mesh.signed_volume(),
        max_turn: f.max_turn,
        crease_fraction: f.crease_fraction,
        crease_edges: f.crease_edges,
    };
    (AddedMass::from_matrix(total), phi, Some(c))
}

/// The dense direct system of a closed mesh: the row-major `n x n` matrix of `direct_row`
/// and the right-hand sides `sum_j S_ij g_j` of the six modes, `g` the generalised normals
/// about `opts.reference_point` (the matrix does not depend on it). The system that
/// [`solve_closed`] factorises, for inspection and tests (e.g. against the representative rows
/// of [`cyclic::representative_rows`]).
///
/// # Errors
/// [`BemError::Mesh`] if the mesh is not a valid closed body, [`BemError::Solve`] if the matrix
/// does not fit in `opts.memory_limit` (or the machine's budget), [`BemError::Invalid`] for a
/// non-finite reference point.
pub fn direct_system(mesh: &Mesh, opts: &Options) -> Result<(Vec<f64>, Vec<[f64; 6]>), BemError> {
    if !opts.reference_point.is_finite() {
        return Err(BemError::Invalid("reference point is not finite".into()));
    }
    mesh.validate_closed()?;
    let n = mesh.len();
    solve::check_memory(
        &format!("the {n} x {n} dense matrix"),
        solve::memory_estimate(n, 6, SolverUsed::Gmres, &GmresOptions::default()),
        opts.memory_limit,
    )?;
    let kp = KPanel::all(mesh);
    let table = FarTable::new(&kp, &opts.far_field);
    let normals = generalized_normals(mesh, opts.reference_point);
    let nm: [Vec<f64>; 6] = std::array::from_fn(|m| normals.iter().map(|v| v[m]).collect());
    Ok(assemble_direct(
        &kp,
        &table,
        &nm,
        &opts.far_field,
        opts.progress,
    ))
}

/// All rows of the direct system (`direct_row`), in parallel: the row-major matrix and the
/// right-hand sides.
fn assemble_direct(
    kp: &[KPanel],
    table: &FarTable,
    nm: &[Vec<f64>; 6],
    ff: &FarField,
    progress: Option<Progress>,
) -> (Vec<f64>, Vec<[f64; 6]>) {
    assemble_rows(kp.len(), progress, |i, row| {
        direct_row(i, kp, table, nm, ff, row)
    })
}

/// The rows `0..n` of a dense system in parallel: `row_fn(i, row)` fills row `i` of the
/// row-major `n x n` matrix and returns its six right-hand sides; progress is reported per row.
fn assemble_rows(
    n: usize,
    progress: Option<Progress>,
    row_fn: impl Fn(usize, &mut [f64]) -> [f64; 6] + Sync,
) -> (Vec<f64>, Vec<[f64; 6]>) {
    let done = AtomicUsize::new(0);
    let mut a = vec![0.0; n * n];
    let mut rhs = vec![[0.0; 6]; n];
    a.par_chunks_mut(n)
        .zip(rhs.par_iter_mut())
        .enumerate()
        .for_each(|(i, (row, b))| {
            *b = row_fn(i, row);
            report_progress(progress, &done, n);
        });
    (a, rhs)
}

const INV_FOUR_PI: f64 = 1.0 / (4.0 * std::f64::consts::PI);

/// Row `i` of the direct system. Pass 1: the one-point far-field rule for every `j != i`
/// (branch-free, vectorisable); pass 2: panels closer than the one-point threshold are
/// recomputed with the Gauss or exact rule ([`kernel::influence`]) and the one-point
/// contribution is replaced. The diagonal is the free term `1 - sum_{j != i} D_ij`. Returns
/// `sum_j S_ij (dphi/dn)_j` for the six modes.
#[allow(clippy::needless_range_loop)] // several structure-of-arrays indexed by j
fn direct_row(
    i: usize,
    kp: &[KPanel],
    t: &FarTable,
    nm: &[Vec<f64>; 6],
    ff: &FarField,
    row: &mut [f64],
) -> [f64; 6] {
    let n = kp.len();
    let x = kp[i].centroid;
    let mut acc = [0.0; 6];
    let sweep = |lo: usize, hi: usize, row: &mut [f64]| far_sweep(t, nm, x, lo, hi, row);
    let p1 = sweep(0, i, row);
    let p2 = sweep(i + 1, n, row);
    for m in 0..6 {
        acc[m] = p1[m] + p2[m];
    }
    for j in 0..n {
        if j == i {
            continue;
        }
        let r2 = t.dist2(j, x);
        if r2 < t.far2[j] {
            let (s, d) = kernel::influence(&kp[j], x, ff);
            let s1 = -t.area[j] / r2.sqrt() * INV_FOUR_PI;
            row[j] = d;
            for m in 0..6 {
                acc[m] += (s - s1) * nm[m][j];
            }
        }
    }
    let (sii, _) = kernel::self_influence(&kp[i]);
    for m in 0..6 {
        acc[m] += sii * nm[m][i];
    }
    row[i] = 0.0;
    let dsum: f64 = row.iter().sum();
    row[i] = 1.0 - dsum;
    acc
}

/// Row `i` of the source (Neumann) system: `row[j] = n_i . grad S_j(x_i)`, `row[i] = 1/2`.
/// Same two-pass scheme as [`direct_row`].
#[allow(clippy::needless_range_loop)] // several structure-of-arrays indexed by j
fn source_row(i: usize, kp: &[KPanel], t: &FarTable, ff: &FarField, row: &mut [f64]) {
    let n = kp.len();
    let x = kp[i].centroid;
    let nx = kp[i].normal;
    let sweep = |lo: usize, hi: usize, row: &mut [f64]| {
        for j in lo..hi {
            let (rx, ry, rz) = (t.cx[j] - x.x, t.cy[j] - x.y, t.cz[j] - x.z);
            let inv = 1.0 / (rx * rx + ry * ry + rz * rz).sqrt();
            // grad_x S = -A (c - x) / (4 pi R^3).
            row[j] =
                -t.area[j] * (rx * nx.x + ry * nx.y + rz * nx.z) * inv * inv * inv * INV_FOUR_PI;
        }
    };
    sweep(0, i, row);
    sweep(i + 1, n, row);
    for j in 0..n {
        if j != i && t.dist2(j, x) < t.far2[j] {
            row[j] = kernel::source_influence(&kp[j], x, ff).1.dot(nx);
        }
    }
    row[i] = 0.5;
}

/// Potential at centroid `i` of the source distributions `q` (six modes):
/// `phi_i = sum_j S_ij q_j`, two-pass as [`direct_row`].
#[allow(clippy::needless_range_loop)] // several structure-of-arrays indexed by j
fn source_potential_row(
    i: usize,
    kp: &[KPanel],
    t: &FarTable,
    q: &[Vec<f64>; 6],
    ff: &FarField,
) -> [f64; 6] {
    let n = kp.len();
    let x = kp[i].centroid;
    let mut acc = [0.0; 6];
    for j in 0..n {
        if j == i {
            continue;
        }
        let r2 = t.dist2(j, x);
        let s = if r2 < t.far2[j] {
            kernel::influence(&kp[j], x, ff).0
        } else {
            -t.area[j] / r2.sqrt() * INV_FOUR_PI
        };
        for m in 0..6 {
            acc[m] += s * q[m][j];
        }
    }
    let (sii, _) = kernel::self_influence(&kp[i]);
    for m in 0..6 {
        acc[m] += sii * q[m][i];
    }
    acc
}

/// The one-point sweep of `direct_row` over `j in lo..hi`: writes `D_ij` into `row` and
/// returns `sum_j S_ij (dphi/dn)_j`. Compiled twice (baseline and AVX2+FMA, chosen at run time:
/// "function multiversioning"); the results agree to round-off.
fn far_sweep(
    t: &FarTable,
    nm: &[Vec<f64>; 6],
    x: DVec3,
    lo: usize,
    hi: usize,
    row: &mut [f64],
) -> [f64; 6] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports the features enabled on `far_sweep_avx2`.
            return unsafe { far_sweep_avx2(t, nm, x, lo, hi, row) };
        }
    }
    far_sweep_body(t, nm, x, lo, hi, row)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn far_sweep_avx2(
    t: &FarTable,
    nm: &[Vec<f64>; 6],
    x: DVec3,
    lo: usize,
    hi: usize,
    row: &mut [f64],
) -> [f64; 6] {
    far_sweep_body(t, nm, x, lo, hi, row)
}

#[inline(always)]
#[allow(clippy::needless_range_loop)] // several structure-of-arrays indexed by j
fn far_sweep_body(
    t: &FarTable,
    nm: &[Vec<f64>; 6],
    x: DVec3,
    lo: usize,
    hi: usize,
    row: &mut [f64],
) -> [f64; 6] {
    // Equal-length slices (no bounds checks) and four independent accumulator lanes per
    // mode (floating-point sums are not reassociated by the compiler otherwise), so that
    // the loop vectorises.
    const L: usize = 4;
    let mut acc = [[0.0f64; L]; 6];
    let r = &mut row[lo..hi];
    let (cx, cy, cz) = (&t.cx[lo..hi], &t.cy[lo..hi], &t.cz[lo..hi]);
    let (ax, ay, az, ar) = (&t.ax[lo..hi], &t.ay[lo..hi], &t.az[lo..hi], &t.area[lo..hi]);
    let nms: [&[f64]; 6] = std::array::from_fn(|m| &nm[m][lo..hi]);
    let len = r.len();
    let main = len - len % L;
    let mut k = 0;
    while k < main {
        // Fixed-length sub-slices: one bounds check per block, none per lane.
        let w = k..k + L;
        let (bx, by, bz) = (&cx[w.clone()], &cy[w.clone()], &cz[w.clone()]);
        let (nax_b, nay_b, naz_b) = (&ax[w.clone()], &ay[w.clone()], &az[w.clone()]);
        let bar = &ar[w.clone()];
        let br = &mut r[w.clone()];
        let mut sv = [0.0f64; L];
        for l in 0..L {
            let (rx, ry, rz) = (bx[l] - x.x, by[l] - x.y, bz[l] - x.z);
            let inv = 1.0 / (rx * rx + ry * ry + rz * rz).sqrt();
            br[l] = (rx * nax_b[l] + ry * nay_b[l] + rz * naz_b[l]) * inv * inv * inv * INV_FOUR_PI;
            sv[l] = -bar[l] * inv * INV_FOUR_PI;
        }
        for m in 0..6 {
            let bn = &nms[m][w.clone()];
            for l in 0..L {
                acc[m][l] += sv[l] * bn[l];
            }
        }
        k += L;
    }
    let mut out = [0.0f64; 6];
    for j in main..len {
        let (rx, ry, rz) = (cx[j] - x.x, cy[j] - x.y, cz[j] - x.z);
        let inv = 1.0 / (rx * rx + ry * ry + rz * rz).sqrt();
        r[j] = (rx * ax[j] + ry * ay[j] + rz * az[j]) * inv * inv * inv * INV_FOUR_PI;
        let sv = -ar[j] * inv * INV_FOUR_PI;
        for m in 0..6 {
            out[m] += sv * nms[m][j];
        }
    }
    for m in 0..6 {
        out[m] += acc[m].iter().sum::<f64>();
    }
    out
}
