//! The chain algorithms over batches, on every core: the CPU backend of `screwbatch dynamics`
//! and the reference that the GPU kernels are held against.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::chain::{Model, aba, crba, rnea};
use crate::error::{Error, Result};
use crate::model::Chain;

/// Which chain algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    /// Inverse dynamics: `(q, q̇, q̈) → τ`.
    Rnea,
    /// The mass matrix: `q → M(q)`, `dof × dof`.
    Crba,
    /// Forward dynamics: `(q, q̇, τ) → q̈`.
    Aba,
}

impl Algorithm {
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Rnea => "rnea",
            Algorithm::Crba => "crba",
            Algorithm::Aba => "aba",
        }
    }

    /// Scalars out per configuration.
    pub fn out_len(self, dof: usize) -> usize {
        match self {
            Algorithm::Crba => dof * dof,
            _ => dof,
        }
    }
}

/// One batch: `n × dof` values in each of `q`, `qd` and `x` (`q̈` for RNEA, `τ` for ABA; CRBA
/// reads `q` alone and `qd`, `x` may be empty).
pub struct Batch<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub x: &'a [f64],
}

impl Batch<'_> {
    /// Refuses ragged, NaN or infinite inputs, naming the input, the row and the joint.
    /// Returns the number of configurations.
    pub fn check(&self, chain: &Chain, algo: Algorithm) -> Result<usize> {
        let dof = chain.dof();
        let n = self.q.len() / dof;
        let mut inputs = vec![("q", self.q)];
        if algo != Algorithm::Crba {
            inputs.push(("q̇ (qd)", self.qd));
            inputs.push((if algo == Algorithm::Rnea { "q̈ (qdd)" } else { "τ (tau)" }, self.x));
        }
        for (name, data) in inputs {
            if data.len() != n * dof || data.len() % dof != 0 {
                return Err(Error::Shape {
                    input: name.into(),
                    message: format!(
                        "{} values, but {n} configurations of {dof} joints need {}",
                        data.len(),
                        n * dof
                    ),
                });
            }
            chain.check_rows(data, name, false)?;
        }
        Ok(n)
    }
}

/// The batch on the f64 reference, on every core: `n × algo.out_len(dof)` values, row-major.
pub fn run_cpu(chain: &Chain, algo: Algorithm, batch: &Batch, gravity: &Vector3<f64>) -> Result<Vec<f64>> {
    let n = batch.check(chain, algo)?;
    let dof = chain.dof();
    let model = Model::new(chain);
    let rows = |d: &'_ [f64], i: usize| -> Vec<f64> {
        if d.is_empty() { vec![0.0; dof] } else { d[i * dof..(i + 1) * dof].to_vec() }
    };
    let out: Vec<Result<Vec<f64>>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let q = &batch.q[i * dof..(i + 1) * dof];
            Ok(match algo {
                Algorithm::Rnea => {
                    rnea(&model, q, &rows(batch.qd, i), &rows(batch.x, i), gravity).as_slice().to_vec()
                }
                // nalgebra is column-major; M is symmetric, but write rows to be plain.
                Algorithm::Crba => crba(&model, q).transpose().as_slice().to_vec(),
                Algorithm::Aba => aba(&model, q, &rows(batch.qd, i), &rows(batch.x, i), gravity)
                    .ok_or_else(|| massless(chain))?
                    .as_slice()
                    .to_vec(),
            })
        })
        .collect();
    let mut flat = Vec::with_capacity(n * algo.out_len(dof));
    for r in out {
        flat.extend(r?);
    }
    Ok(flat)
}

/// ABA divides by each joint's articulated inertia about its axis; it is zero when nothing with
/// mass moves with the joint.
pub(crate) fn massless(chain: &Chain) -> Error {
    let names: Vec<&str> = chain
        .joints()
        .iter()
        .zip(chain.link_inertias())
        .rev()
        .take_while(|(_, b)| b.mass == 0.0)
        .map(|(j, _)| j.name.as_str())
        .collect();
    Error::Unsupported(format!(
        "'{}': forward dynamics needs mass beyond every joint, but nothing with mass moves with joint(s) {}: give the URDF links <inertial> elements",
        chain.name(),
        names.join(", ")
    ))
}
