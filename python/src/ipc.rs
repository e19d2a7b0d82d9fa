//! `ipc`: the intrinsically passive controller of section 3.3.4 on a robot's tree, over a batch
//! of items (`screwbatch::dynamics::ipc`), the GIL released while it runs.

use crate::arrays::{array, as_slice};
use crate::errors::err;
use crate::tree::Tree;
use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screwbatch::batch::Poses;
use screwbatch::dynamics::ipc::{Ipc, IpcGains, IpcItem, SETTLED};
use screwbatch::dynamics::network::{NetworkSteps, Supervisor};
use screwbatch::lie::{Pose, Twist};

fn shaped<'a>(a: &'a PyReadonlyArrayDyn<'_, f64>, name: &str, shape: &[usize]) -> PyResult<&'a [f64]> {
    if a.shape() != shape {
        return Err(PyValueError::new_err(format!("{name}: shape {:?}, expected {shape:?}", a.shape())));
    }
    as_slice(a, name)
}

/// `q0` `(N, nq)`; `gains` `(N, 7)`: k_tip, k_tip_rot, k_v, k_v_rot, damping, mass,
/// joint_damping; `x_v` `(N, 4, 4)` and `x_v_twist` `(N, 6)` or None (the supervisor still at
/// the object's start). Returns the run's arrays, records by items.
#[pyfunction]
#[pyo3(signature = (tree, tips, q0, gains, squeeze, x_v, x_v_twist, dt, steps, record_every))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ipc<'py>(
    py: Python<'py>,
    tree: PyRef<'py, Tree>,
    tips: Vec<String>,
    q0: PyReadonlyArrayDyn<'py, f64>,
    gains: PyReadonlyArrayDyn<'py, f64>,
    squeeze: f64,
    x_v: Option<PyReadonlyArrayDyn<'py, f64>>,
    x_v_twist: Option<PyReadonlyArrayDyn<'py, f64>>,
    dt: f64,
    steps: usize,
    record_every: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let model = tree.model();
    let nq = model.nq();
    let n = q0.shape().first().copied().unwrap_or(0);
    let q = shaped(&q0, "q0", &[n, nq])?;
    let g = shaped(&gains, "gains", &[n, 7])?;
    let x = x_v.as_ref().map(|a| shaped(a, "x_v", &[n, 4, 4])).transpose()?;
    let x = x
        .map(|x| -> PyResult<Poses> {
            let poses = Poses::new(x.to_vec()).map_err(err)?;
            poses.check_rigid("x_v").map_err(err)?;
            Ok(poses)
        })
        .transpose()?;
    let xt = x_v_twist.as_ref().map(|a| shaped(a, "x_v_twist", &[n, 6])).transpose()?;
    if let Some(k) = xt.and_then(|t| t.iter().position(|v| !v.is_finite())) {
        return Err(PyValueError::new_err(format!(
            "x_v_twist: row {}, entry {} is not finite",
            k / 6,
            k % 6
        )));
    }
    let tips_idx = model.frames_named(&tips).map_err(err)?;
    let items: Vec<IpcItem> = (0..n)
        .map(|i| {
            let r = &g[7 * i..7 * i + 7];
            let gains = IpcGains {
                k_tip: r[0],
                k_tip_rot: r[1],
                k_v: r[2],
                k_v_rot: r[3],
                damping: r[4],
                mass: r[5],
                joint_damping: r[6],
            };
            let supervisor = x.as_ref().map(|x| Supervisor {
                start: x.item(i),
                twist: xt.map_or(Twist::zero(), |t| {
                    Twist::from_vector(&nalgebra::Vector6::from_column_slice(&t[6 * i..6 * i + 6]))
                }),
            });
            IpcItem { q0: q[nq * i..nq * (i + 1)].to_vec(), gains, supervisor }
        })
        .collect();
    let ipc = Ipc { tree: model, tips: tips_idx, squeeze };
    let steps = NetworkSteps { dt, steps, record_every };
    let runs = py.detach(|| ipc.simulate(&items, &steps)).map_err(err)?;
    let records = runs.first().map_or(0, |r| r.time.len());
    let by_records = |f: &dyn Fn(&screwbatch::dynamics::ipc::IpcRun) -> &Vec<f64>| {
        let mut out = vec![0.0; records * n];
        for (i, r) in runs.iter().enumerate() {
            for (k, x) in f(r).iter().enumerate() {
                out[k * n + i] = *x;
            }
        }
        out
    };
    let out = PyDict::new(py);
    out.set_item("time", array(py, runs.first().map_or(vec![], |r| r.time.clone()), &[records])?)?;
    let robot = by_records(&|r| &r.robot_energy);
    let controller = by_records(&|r| &r.controller_energy);
    let energy: Vec<f64> = robot.iter().zip(&controller).map(|(a, b)| a + b).collect();
    out.set_item("energy", array(py, energy, &[records, n])?)?;
    out.set_item("robot_energy", array(py, robot, &[records, n])?)?;
    out.set_item("controller_energy", array(py, controller, &[records, n])?)?;
    out.set_item("dissipated", array(py, by_records(&|r| &r.dissipated), &[records, n])?)?;
    out.set_item("supervisor_work", array(py, by_records(&|r| &r.supervisor_work), &[records, n])?)?;
    let poses = |f: &dyn Fn(&screwbatch::dynamics::ipc::IpcRun) -> &Vec<Pose>| -> Vec<f64> {
        runs.iter()
            .flat_map(|r| f(r).iter().flat_map(|p| p.to_matrix().transpose().as_slice().to_vec()))
            .collect()
    };
    let f = ipc.tips.len();
    out.set_item("tips", array(py, poses(&|r| &r.tips), &[n, f, 4, 4])?)?;
    out.set_item("tip_targets", array(py, poses(&|r| &r.tip_targets), &[n, f, 4, 4])?)?;
    out.set_item("q", array(py, runs.iter().flat_map(|r| r.q.clone()).collect(), &[n, nq])?)?;
    out.set_item("largest_rise", array(py, runs.iter().map(|r| r.largest_rise).collect(), &[n])?)?;
    out.set_item("passive", PyArray1::from_vec(py, runs.iter().map(|r| r.passive()).collect()))?;
    out.set_item("settled", PyArray1::from_vec(py, runs.iter().map(|r| r.settled(SETTLED)).collect()))?;
    Ok(out)
}
