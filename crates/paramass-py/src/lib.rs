//! `paramass._paramass`: the Python binding of paramass (PyO3). The Python package
//! `paramass` (`python/paramass/__init__.py`) re-exports these functions with their documented
//! signatures; the `.pyi` stub gives their types.
//!
//! Every result is built by the same code as the command line's `--json` (the `*_json`
//! functions of `paramass_cli::commands`), converted to Python objects; time histories and
//! per-run records cross the boundary as numpy arrays. Errors carry the command line's one-line
//! messages: a bad deck raises `DeckError`, a bad mesh or profile `MeshError` (both subclasses
//! of `ValueError`), other bad arguments `ValueError`, a computation that failed
//! `RuntimeError`. Long work runs with the GIL released and stops on Ctrl-C
//! (`KeyboardInterrupt`).

mod atmo;
mod bem;
mod deck;
mod mc;

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3::IntoPyObjectExt;

use paramass_cli::output::{one_line, BadInput};

// Module `paramass` (where the package re-exports them), so that they pickle by name (an
// error raised on a Dask worker reaches the client as itself).
create_exception!(
    paramass,
    DeckError,
    PyValueError,
    "A bad input deck: the message names the file (or `<string>`, `<dict>`), the field or line, and the allowed range."
);
create_exception!(
    paramass,
    MeshError,
    PyValueError,
    "A bad mesh or profile: the message names the defect (panel, vertex, edge, line of the file)."
);

/// True when the error was caused by the user's input (the CLI's exit code 2).
pub(crate) fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<BadInput>().is_some())
}

/// A CLI error as a Python exception: bad input as `DeckError`, the rest as `RuntimeError`,
/// with the CLI's one-line message.
pub(crate) fn deck_err(e: anyhow::Error) -> PyErr {
    let msg = one_line(&e);
    if is_bad_input(&e) {
        DeckError::new_err(msg)
    } else {
        PyRuntimeError::new_err(msg)
    }
}

/// A JSON value as Python objects (dict, list, str, int, float, bool, None).
pub(crate) fn to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => {
            if let Some(i) = n.as_u64() {
                i.into_bound_py_any(py)?
            } else if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)?
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?
            }
        }
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// `paramass.run(deck)`: the document of `paramass run DECK --json` as a dict.
#[pyfunction]
fn run<'py>(py: Python<'py>, deck: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let d = deck::Deck::coerce(deck)?;
    let case = &d.get().case;
    let v = py
        .detach(|| paramass_cli::commands::run::run_json(case))
        .map_err(deck_err)?;
    to_py(py, &v)
}

/// `paramass.loads(deck)`: the document of `paramass loads DECK --json` as a dict.
#[pyfunction]
fn loads<'py>(py: Python<'py>, deck: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let d = deck::Deck::coerce(deck)?;
    let case = &d.get().case;
    let v = py
        .detach(|| paramass_cli::commands::loads::loads_json(case))
        .map_err(deck_err)?;
    to_py(py, &v)
}

/// An added-mass method by its deck name, or a `ValueError` listing the names.
pub(crate) fn method_kind(method: Option<&str>) -> PyResult<Option<paramass::methods::MethodKind>> {
    method
        .map(|m| {
            m.parse::<paramass::methods::MethodKind>()
                .map_err(|e| PyValueError::new_err(format!("method `{m}` is not allowed: {e}")))
        })
        .transpose()
}

/// `paramass.simulate(deck, method=None)`: `{"history": {column: ndarray}, "summary": dict}`.
#[pyfunction]
#[pyo3(signature = (deck, method=None))]
fn simulate<'py>(
    py: Python<'py>,
    deck: &Bound<'py, PyAny>,
    method: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use numpy::PyArray1;
    use paramass_cli::commands::simulate::{history_values, simulate_json, HISTORY_COLUMNS};
    let d = deck::Deck::coerce(deck)?;
    let kind = method_kind(method)?;
    let case = &d.get().case;
    let (mut summary, r) = py.detach(|| simulate_json(case, kind)).map_err(deck_err)?;
    if let Some(o) = summary.as_object_mut() {
        // The files `paramass simulate --out` writes: none here.
        o.remove("files");
    }
    let n = r.history.len();
    let mut columns: Vec<Vec<Option<f64>>> = (0..HISTORY_COLUMNS.len())
        .map(|_| Vec::with_capacity(n))
        .collect();
    for s in &r.history {
        for (c, v) in columns.iter_mut().zip(history_values(s)) {
            c.push(v);
        }
    }
    let history = PyDict::new(py);
    let add = |name: &str, col: &[Option<f64>]| -> PyResult<()> {
        if col.iter().all(Option::is_none) {
            return Ok(());
        }
        let v: Vec<f64> = col.iter().map(|x| x.unwrap_or(f64::NAN)).collect();
        if let Some(i) = v.iter().position(|x| x.is_infinite()) {
            return Err(PyRuntimeError::new_err(format!(
                "internal error: the history `{name}` is not finite at sample {i}; nothing was returned. Please report this with the input that caused it"
            )));
        }
        history.set_item(name, PyArray1::from_vec(py, v))
    };
    for (name, col) in HISTORY_COLUMNS.iter().zip(&columns) {
        add(name, col)?;
    }
    let riser: Vec<Option<f64>> = r.history.iter().map(|s| s.riser_length_m).collect();
    add("riser_length_m", &riser)?;
    let out = PyDict::new(py);
    out.set_item("history", history)?;
    out.set_item("summary", to_py(py, &summary)?)?;
    Ok(out)
}

/// The package's native module.
#[pymodule]
fn _paramass(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DeckError", py.get_type::<DeckError>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("EXAMPLE_DECK", paramass::deck::EXAMPLE_DECK)?;
    m.add_class::<deck::Deck>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    mc::register(m)?;
    atmo::register(m)?;
    bem::register(m)?;
    Ok(())
}
