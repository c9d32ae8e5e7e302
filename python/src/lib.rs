//! The Python module `tacit_reach._native`: the replication's configuration,
//! runs as numpy arrays, Table I, the claims and the assessment, the torque
//! decomposition, and a per-step interface to the arm ([`Simulation`]) on
//! which the Gymnasium environment (`tacit_reach.env`, in Python) is built.
//!
//! Everything that simulates releases the GIL while it runs (`Python::detach`,
//! PyO3's new name for `allow_threads`), except `Simulation.step`, which
//! holds it: a control step takes a few microseconds, less than releasing
//! and taking the GIL back would cost, and an ODE arm must stay on the
//! thread that built it.

mod config;
mod convert;
mod episode;
mod guard;
mod runs;
mod simulation;
mod vector;

use pyo3::prelude::*;

pub use config::PyConfig;
pub use runs::PyRun;
pub use simulation::Simulation;

pyo3::create_exception!(
    _native,
    ConfigError,
    pyo3::exceptions::PyValueError,
    "A configuration that cannot be loaded: an unknown key, a value of the wrong type or out of its range, a malformed TOML text or an unreadable file. `key` is the dotted key it is about (such as `controller.k`), or None."
);
pyo3::create_exception!(
    _native,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "A simulation that stopped: it diverged (naming the step, the time and the value), or the engine refused a step."
);

/// The native part of the `tacit_reach` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyConfig>()?;
    m.add_class::<PyRun>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<vector::VectorSimulation>()?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::table1, m)?)?;
    m.add_function(wrap_pyfunction!(runs::replicate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::decompose, m)?)?;
    m.add_function(wrap_pyfunction!(runs::read_series, m)?)?;
    m.add("ConfigError", m.py().get_type::<ConfigError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("PRESETS", tacit_reach::config::PRESETS.to_vec())?;
    // The registered control laws, by name (PD, the baseline, first).
    m.add("LAWS", tacit_reach::config::laws::Law::names().to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // numpy's C API is looked up once, on first use; done here, at import,
    // so that a first array made while Ctrl-C is pending cannot find the
    // lookup interrupted (a panic, "Failed to access NumPy array API
    // capsule").
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    Ok(())
}
