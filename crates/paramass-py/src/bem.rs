//! Boundary elements: `added_mass` of any mesh given as arrays, `added_mass_profile` of a body
//! or shell of revolution, `read_mesh` of a mesh file. The solve runs on its own thread while
//! the calling thread waits with the GIL released and checks for Ctrl-C.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use paramass_bem::axisym::Meridian;
use paramass_bem::mesh::io::DEFAULT_MERGE_REL;
use paramass_bem::{
    solve, BemError, Body, FormulationChoice, Mesh, MeshError as LibMeshError, Solution,
    SolveOptions, SolverChoice, SymmetryChoice,
};
use paramass_cli::commands::bem::solution_json;

use crate::{to_py, MeshError};

/// Largest accepted density, kg/m^3 (as `paramass bem --rho`).
const RHO_MAX: f64 = 1e5;
/// Smallest accepted density, kg/m^3.
const RHO_MIN: f64 = 1e-9;
/// Largest accepted reference-point coordinate, m.
const ABOUT_MAX: f64 = 1e6;

/// The solver's error as the Python exception `paramass bem` would make of it (bad input:
/// `MeshError`/`ValueError`/`MemoryError`; a failed solve: `RuntimeError`), with its message.
fn bem_error(e: BemError, source: &str) -> PyErr {
    match &e {
        BemError::Mesh(LibMeshError::Inverted { .. })
        | BemError::Mesh(LibMeshError::Inconsistent { .. }) => {
            MeshError::new_err(format!("{source}: {e} (pass reorient=True)"))
        }
        // The density and the reference point are checked before the solve: what the solver
        // calls an invalid option is then the geometry (a profile too coarse, a symmetry the
        // mesh does not have).
        BemError::Mesh(_) | BemError::Axisym(_) | BemError::Invalid(_) => {
            MeshError::new_err(format!("{source}: {e}"))
        }
        BemError::Solve(paramass_bem::solve::SolveError::OutOfMemory { .. }) => {
            PyMemoryError::new_err(format!("{source}: {e}"))
        }
        BemError::Solve(_) | BemError::NonFinite { .. } => {
            PyRuntimeError::new_err(format!("{source}: {e}"))
        }
    }
}

/// Unwinds out of a cancelled solve (through [`std::panic::resume_unwind`]: no panic message).
struct Cancelled;

/// The options of a solve, without the progress callback (set on the solver's thread).
#[derive(Clone, Copy)]
struct Plain {
    density: f64,
    reference_point: DVec3,
    formulation: FormulationChoice,
    solver: SolverChoice,
    symmetry: SymmetryChoice,
    memory_limit: Option<u64>,
}

/// Solves on a thread of its own; the caller waits with the GIL released and, on Ctrl-C,
/// raises `KeyboardInterrupt` at once. A cancelled closed-body assembly stops at its next
/// progress report; a factorisation already under way finishes on its thread and is dropped.
fn solve_interruptibly(
    py: Python<'_>,
    body: Body,
    o: Plain,
) -> PyResult<Result<Solution, BemError>> {
    let cancel = Arc::new(AtomicBool::new(false));
    let (tx, rx) = mpsc::channel();
    // Waited on with the GIL released: shared with that closure through a lock.
    let rx = std::sync::Mutex::new(rx);
    let flag = cancel.clone();
    std::thread::Builder::new()
        .name("paramass-solve".into())
        .spawn(move || {
            let progress = move |_done: usize, _total: usize| {
                if flag.load(Ordering::Relaxed) {
                    std::panic::resume_unwind(Box::new(Cancelled));
                }
            };
            let opts = SolveOptions {
                density: o.density,
                reference_point: o.reference_point,
                formulation: o.formulation,
                solver: o.solver,
                symmetry: o.symmetry,
                memory_limit: o.memory_limit,
                progress: Some(&progress),
            };
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| solve(&body, &opts)));
            let _ = tx.send(r.map_err(|p| {
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "cancelled".into())
            }));
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the solver's thread: {e}")))?;
    loop {
        let wait = || {
            let rx = rx.lock().unwrap_or_else(|p| p.into_inner());
            rx.recv_timeout(Duration::from_millis(50))
        };
        match py.detach(wait) {
            Ok(Ok(r)) => return Ok(r),
            Ok(Err(msg)) => {
                return Err(PyRuntimeError::new_err(format!(
                    "internal error: the solver stopped: {msg}. Please report this with the input that caused it"
                )))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "internal error: the solver's thread ended without a result",
                ))
            }
        }
    }
}

fn check_rho_about(rho: f64, about: (f64, f64, f64)) -> PyResult<DVec3> {
    if !(rho.is_finite() && (RHO_MIN..=RHO_MAX).contains(&rho)) {
        return Err(PyValueError::new_err(format!(
            "rho {rho}: must be a density in [{RHO_MIN:e}, {RHO_MAX:e}] kg/m^3"
        )));
    }
    let p = DVec3::new(about.0, about.1, about.2);
    if !p.is_finite() || p.abs().max_element() > ABOUT_MAX {
        return Err(PyValueError::new_err(format!(
            "about ({}, {}, {}): each coordinate must be finite and in [-{ABOUT_MAX:e}, {ABOUT_MAX:e}] m",
            about.0, about.1, about.2
        )));
    }
    Ok(p)
}

/// The 6x6 matrix as a numpy array, and the report document.
fn result<'py>(
    py: Python<'py>,
    source: &str,
    sol: &Solution,
    mut warnings: Vec<String>,
    wall: Instant,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
    warnings.extend(sol.warnings.iter().cloned());
    let doc = solution_json(source, sol, warnings, wall).map_err(crate::deck_err)?;
    let m = sol.added_mass.m;
    let a = Array2::from_shape_fn((6, 6), |(i, j)| m[i][j]);
    Ok((PyArray2::from_owned_array(py, a), to_py(py, &doc)?))
}

/// `added_mass(vertices, faces, ...)`: faces is an (m, 3) or (m, 4) integer array; in a quad
/// array a triangle repeats a vertex or pads with -1.
#[pyfunction]
#[pyo3(signature = (vertices, faces, rho, about, formulation, method, solver, symmetry, reorient, merge, memory_limit_bytes, source))]
#[allow(clippy::too_many_arguments)]
fn _added_mass<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    rho: f64,
    about: (f64, f64, f64),
    formulation: &str,
    method: Option<&str>,
    solver: &str,
    symmetry: &str,
    reorient: bool,
    merge: bool,
    memory_limit_bytes: Option<u64>,
    source: &str,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
    let wall = Instant::now();
    let reference_point = check_rho_about(rho, about)?;
    let v = vertices.as_array();
    if v.ncols() != 3 {
        return Err(MeshError::new_err(format!(
            "{source}: vertices must be an (n, 3) array, got (n, {})",
            v.ncols()
        )));
    }
    let f = faces.as_array();
    if !(f.ncols() == 3 || f.ncols() == 4) {
        return Err(MeshError::new_err(format!(
            "{source}: faces must be an (m, 3) array of triangles or (m, 4) of quads (a triangle pads with -1), got (m, {})",
            f.ncols()
        )));
    }
    let formulation = match (formulation, method) {
        ("open", Some(m)) => {
            return Err(PyValueError::new_err(format!(
            "method={m:?} does not apply to formulation=\"open\" (it sets the closed-body method)"
        )))
        }
        ("open", None) => FormulationChoice::Open,
        ("auto" | "closed", Some("source")) => FormulationChoice::ClosedSource,
        ("closed", None | Some("direct")) | ("auto", Some("direct")) => {
            FormulationChoice::ClosedDirect
        }
        ("auto", None) => FormulationChoice::Auto,
        (_, Some(m)) if !["direct", "source"].contains(&m) => {
            return Err(PyValueError::new_err(format!(
                "method `{m}` is not allowed: one of direct, source"
            )))
        }
        (f, _) => {
            return Err(PyValueError::new_err(format!(
                "formulation `{f}` is not allowed: one of auto, closed, open"
            )))
        }
    };
    let solver = match solver {
        "auto" => SolverChoice::Auto,
        "lu" => SolverChoice::Lu,
        "gmres" => SolverChoice::Gmres,
        s => {
            return Err(PyValueError::new_err(format!(
                "solver `{s}` is not allowed: one of auto, lu, gmres"
            )))
        }
    };
    let symmetry = match symmetry {
        "auto" => SymmetryChoice::Auto,
        "none" => SymmetryChoice::None,
        s => {
            return Err(PyValueError::new_err(format!(
                "symmetry `{s}` is not allowed: one of auto, none"
            )))
        }
    };
    let points: Vec<DVec3> = v
        .rows()
        .into_iter()
        .map(|r| DVec3::new(r[0], r[1], r[2]))
        .collect();
    let mut face_list: Vec<Vec<usize>> = Vec::with_capacity(f.nrows());
    for (i, row) in f.rows().into_iter().enumerate() {
        let mut face = Vec::with_capacity(4);
        for (k, &x) in row.iter().enumerate() {
            match x {
                -1 if k == 3 => {}
                x if x < 0 => {
                    return Err(MeshError::new_err(format!(
                        "{source}: faces[{i}, {k}] = {x}: a vertex index must be >= 0 (-1 pads a triangle in the 4th column only)"
                    )))
                }
                x => face.push(x as usize),
            }
        }
        face_list.push(face);
    }
    let mut warnings = Vec::new();
    let body = py.detach(|| -> Result<Body, String> {
        let mut mesh = Mesh::new(points, &face_list).map_err(|e| format!("{source}: {e}"))?;
        if merge {
            // As the file readers do: at the wrong scale or offset the merge would collapse
            // panels, so the scale is checked first.
            paramass_bem::mesh::diagnose::check_scale(&mesh)
                .map_err(|e| format!("{source}: {e}"))?;
            let tol = DEFAULT_MERGE_REL * mesh.bbox_diagonal();
            mesh.merge_vertices(tol)
                .map_err(|e| format!("{source}: {e}"))?;
        }
        if reorient {
            let k = mesh.reorient();
            if k > 0 {
                warnings.push(format!(
                    "reorient=True flipped {k} of {} panels",
                    mesh.len()
                ));
            }
        }
        Ok(Body::Mesh(mesh))
    });
    let body = body.map_err(MeshError::new_err)?;
    let opts = Plain {
        density: rho,
        reference_point,
        formulation,
        solver,
        symmetry,
        memory_limit: memory_limit_bytes,
    };
    let sol = solve_interruptibly(py, body, opts)?.map_err(|e| bem_error(e, source))?;
    result(py, source, &sol, warnings, wall)
}

/// `added_mass_profile(x, r, ...)`: a meridian `(x, r)` about the x axis, curved elements
/// through its points (as `paramass bem --profile`).
#[pyfunction]
#[pyo3(signature = (x, r, rho, about, memory_limit_bytes))]
fn _added_mass_profile<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    r: PyReadonlyArray1<'py, f64>,
    rho: f64,
    about: (f64, f64, f64),
    memory_limit_bytes: Option<u64>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
    let wall = Instant::now();
    let reference_point = check_rho_about(rho, about)?;
    let source = "profile (x, r arrays, axis x)";
    let (x, r) = (x.as_array(), r.as_array());
    if x.len() != r.len() {
        return Err(MeshError::new_err(format!(
            "{source}: x and r differ in length ({} and {})",
            x.len(),
            r.len()
        )));
    }
    let points: Vec<(f64, f64)> = x.iter().copied().zip(r.iter().copied()).collect();
    let m = Meridian::new(&points)
        .and_then(|m| m.with_interpolated_midpoints())
        .map_err(|e| MeshError::new_err(format!("{source}: {e}")))?;
    let opts = Plain {
        density: rho,
        reference_point,
        formulation: FormulationChoice::Auto,
        solver: SolverChoice::Auto,
        symmetry: SymmetryChoice::Auto,
        memory_limit: memory_limit_bytes,
    };
    let sol =
        solve_interruptibly(py, Body::Revolution(m), opts)?.map_err(|e| bem_error(e, source))?;
    result(py, source, &sol, Vec::new(), wall)
}

/// A mesh as arrays: vertices and faces.
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// `read_mesh(path)`: the vertices (n, 3) and faces (m, 3) for triangles only, (m, 4)
/// otherwise (a triangle padded with -1), as the file readers give them (near-duplicate
/// vertices merged).
#[pyfunction]
fn _read_mesh<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<MeshArrays<'py>> {
    let mesh = py
        .detach(|| paramass_bem::mesh::io::read_mesh(&path))
        .map_err(|e| MeshError::new_err(e.to_string()))?;
    let v = Array2::from_shape_fn((mesh.vertices.len(), 3), |(i, k)| mesh.vertices[i][k]);
    let width = if mesh.panels.iter().all(|p| p.n_nodes == 3) {
        3
    } else {
        4
    };
    let f = Array2::from_shape_fn((mesh.panels.len(), width), |(i, k)| {
        let p = &mesh.panels[i];
        if k < p.n_nodes {
            p.nodes[k] as i64
        } else {
            -1
        }
    });
    Ok((
        PyArray2::from_owned_array(py, v),
        PyArray2::from_owned_array(py, f),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_added_mass, m)?)?;
    m.add_function(wrap_pyfunction!(_added_mass_profile, m)?)?;
    m.add_function(wrap_pyfunction!(_read_mesh, m)?)?;
    Ok(())
}
