//! The `Gpu` class (an adapter opened once and shared), the default GPU, and `adapters()`.

use crate::errors::err;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screwbatch::gpu::{GpuContext, GpuOptions};
use std::sync::{Arc, OnceLock};

/// A GPU: the adapter and its device, with the compiled pipelines, made once and shared by every
/// call that names it.
#[pyclass(frozen, module = "screwbatch._screwbatch")]
pub(crate) struct Gpu {
    pub(crate) context: Arc<GpuContext>,
}

#[pymethods]
impl Gpu {
    #[new]
    #[pyo3(signature = (adapter=None, fallback=false))]
    fn new(py: Python<'_>, adapter: Option<String>, fallback: bool) -> PyResult<Self> {
        let mut options = GpuOptions::from_env();
        if adapter.is_some() {
            options.adapter = adapter;
        }
        options.fallback = fallback;
        let context = py.detach(|| GpuContext::new(&options)).map_err(err)?;
        Ok(Self { context: Arc::new(context) })
    }

    /// The adapter's name.
    #[getter]
    fn name(&self) -> String {
        self.context.adapter().name.clone()
    }

    /// Whether the adapter computes in f64 (SHADER_F64).
    #[getter]
    fn supports_f64(&self) -> bool {
        self.context.supports_f64()
    }

    fn __repr__(&self) -> String {
        format!("Gpu({})", self.context.adapter().line())
    }
}

/// The GPU that `backend="gpu"` means without a `Gpu` object: the environment's choice
/// (`WGPU_ADAPTER_NAME`, `WGPU_BACKEND`), opened at the first call that needs it.
pub(crate) fn default_gpu(py: Python<'_>) -> screwbatch::Result<Arc<GpuContext>> {
    py.detach(default_gpu_detached)
}

/// [`default_gpu`], for a caller that has released the GIL.
pub(crate) fn default_gpu_detached() -> screwbatch::Result<Arc<GpuContext>> {
    static DEFAULT: OnceLock<Arc<GpuContext>> = OnceLock::new();
    if let Some(c) = DEFAULT.get() {
        return Ok(c.clone());
    }
    let context = GpuContext::new(&GpuOptions::from_env())?;
    Ok(DEFAULT.get_or_init(|| Arc::new(context)).clone())
}

/// Every adapter wgpu finds, as dicts.
#[pyfunction]
pub(crate) fn adapters(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    py.detach(GpuContext::adapters)
        .into_iter()
        .map(|a| {
            let d = PyDict::new(py);
            d.set_item("name", a.name)?;
            d.set_item("backend", a.backend)?;
            d.set_item("device_type", a.device_type)?;
            d.set_item("driver", a.driver)?;
            d.set_item("shader_f64", a.shader_f64)?;
            d.set_item("timestamp_query", a.timestamp_query)?;
            d.set_item("u64_pairs", a.u64_pairs)?;
            d.set_item("texel_loads", a.texel_loads)?;
            d.set_item("max_storage_buffer_binding_size", a.max_storage_buffer_binding_size)?;
            Ok(d)
        })
        .collect()
}
