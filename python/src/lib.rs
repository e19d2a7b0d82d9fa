//! The Python module `screwbatch._screwbatch`: a thin layer over the batched API
//! (`screwbatch::batch`). It takes C-contiguous float64 arrays, and float32 ones for forward
//! kinematics and Jacobians (the Python package, `screwbatch/__init__.py`, converts whatever
//! it is given once), reads them without a copy, releases the GIL while the kernels run, and
//! hands the results to NumPy without a copy (float32 results of the f64-only calls are
//! narrowed once). Long calls hear the interpreter's signals as they go ([`Signals`]): Ctrl-C
//! stops them within a block of work and raises `KeyboardInterrupt`.

mod arrays;
mod blocks;
mod constraints;
mod errors;
mod gpu;
mod ipc;
mod placement;
mod robot;
mod signals;
mod springs;
mod studies;
mod tree;
mod view;

use pyo3::prelude::*;

use gpu::{Gpu, adapters};
use robot::Robot;
use studies::{capability, defaults, merge_workspace, workspace};

/// The built-in robots' names.
#[pyfunction]
fn builtins() -> Vec<&'static str> {
    screwbatch::model::builtin::NAMES.to_vec()
}

#[pymodule]
fn _screwbatch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<tree::Tree>()?;
    m.add_class::<Gpu>()?;
    m.add_class::<springs::Spring>()?;
    m.add_function(wrap_pyfunction!(adapters, m)?)?;
    m.add_function(wrap_pyfunction!(constraints::constraint_projector, m)?)?;
    m.add_function(wrap_pyfunction!(constraints::constrained_aba, m)?)?;
    m.add_function(wrap_pyfunction!(constraints::tree_constraint_projector, m)?)?;
    m.add_function(wrap_pyfunction!(constraints::tree_constrained_aba, m)?)?;
    m.add_function(wrap_pyfunction!(builtins, m)?)?;
    m.add_function(wrap_pyfunction!(tree::load_model, m)?)?;
    m.add_function(wrap_pyfunction!(workspace, m)?)?;
    m.add_function(wrap_pyfunction!(merge_workspace, m)?)?;
    m.add_function(wrap_pyfunction!(capability, m)?)?;
    m.add_function(wrap_pyfunction!(ipc::ipc, m)?)?;
    m.add_function(wrap_pyfunction!(placement::place, m)?)?;
    m.add_function(wrap_pyfunction!(view::view, m)?)?;
    m.add("DEFAULTS", defaults(m.py())?)?;
    Ok(())
}
