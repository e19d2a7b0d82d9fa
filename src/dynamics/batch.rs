//! The chain algorithms over batches, on every core: the CPU backend of `screwbatch dynamics`
//! and the reference that the GPU kernels are held against.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::chain::{Model, aba, crba, rnea};
use crate::error::{Error, Result};
use crate::layout::Real;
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
    pub const ALL: [Algorithm; 3] = [Algorithm::Rnea, Algorithm::Crba, Algorithm::Aba];

    /// As the command line and Python spell it.
    ///
    /// ```
    /// use screwbatch::dynamics::Algorithm;
    /// assert_eq!(Algorithm::ALL.map(Algorithm::name), ["rnea", "crba", "aba"]);
    /// assert_eq!("aba".parse::<Algorithm>()?, Algorithm::Aba);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Rnea => "rnea",
            Algorithm::Crba => "crba",
            Algorithm::Aba => "aba",
        }
    }

    /// Scalars out per configuration.
    ///
    /// ```
    /// use screwbatch::dynamics::Algorithm;
    /// assert_eq!((Algorithm::Crba.out_len(7), Algorithm::Rnea.out_len(7)), (49, 7)); // M is dof × dof
    /// ```
    pub fn out_len(self, dof: usize) -> usize {
        match self {
            Algorithm::Crba => dof * dof,
            _ => dof,
        }
    }
}

crate::names::named!(Algorithm, "algorithms", "algorithm");

/// One batch of states: `n × dof` values in each of `q`, `qd` and `qdd_or_tau`, in f64 or (for
/// the f32 kernels) f32. CRBA reads `q` alone (`qd` and `qdd_or_tau` may be empty).
pub struct Batch<'a, T: Real = f64> {
    pub q: &'a [T],
    pub qd: &'a [T],
    /// What drives the algorithm besides the state: the accelerations `q̈` for RNEA, the joint
    /// forces `τ` for ABA.
    pub qdd_or_tau: &'a [T],
}

impl<T: Real> Batch<'_, T> {
    /// Refuses ragged, NaN or infinite inputs, naming the input, the row and the joint.
    /// Returns the number of configurations.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::dynamics::{Algorithm, Batch};
    /// let ur5e = Chain::builtin("ur5e")?;
    /// let (q, mut qd) = (vec![0.1; 12], vec![0.0; 12]);
    /// assert_eq!(Batch { q: &q, qd: &qd, qdd_or_tau: &qd }.check(&ur5e, Algorithm::Rnea)?, 2);
    /// qd[8] = f64::NAN;
    /// let e = Batch { q: &q, qd: &qd, qdd_or_tau: &q }.check(&ur5e, Algorithm::Aba).unwrap_err().to_string();
    /// assert!(e.contains("row 1") && e.contains("elbow_joint"), "{e}"); // entry 8: row 1, joint 2
    /// let e = Batch { q: &q, qd: &q[..6], qdd_or_tau: &q }.check(&ur5e, Algorithm::Rnea).unwrap_err().to_string();
    /// assert_eq!(e, "q̇ (qd): 6 values, but 2 configurations of 6 joints need 12");
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn check(&self, chain: &Chain, algo: Algorithm) -> Result<usize> {
        let dof = chain.dof();
        let n = self.q.len() / dof;
        let mut inputs = vec![("q", self.q)];
        if algo != Algorithm::Crba {
            inputs.push(("q̇ (qd)", self.qd));
            inputs.push((if algo == Algorithm::Rnea { "q̈ (qdd)" } else { "τ (tau)" }, self.qdd_or_tau));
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
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::Chain;
/// use screwbatch::dynamics::{Algorithm, Batch, Model, crba, run_cpu};
/// let ur5e = Chain::builtin("ur5e")?;
/// let q = [0.3, -1.2, 1.4, -0.6, 1.1, 0.2, 0.0, 0.5, -0.5, 1.0, 0.1, 0.2]; // two configurations
/// let m = run_cpu(&ur5e, Algorithm::Crba, &Batch { q: &q, qd: &[], qdd_or_tau: &[] }, &Vector3::zeros())?;
/// assert_eq!(m.len(), 2 * 36); // row-major 6 × 6 per configuration
/// assert_eq!(m[36..], *crba(&Model::new(&ur5e), &q[6..]).transpose().as_slice());
/// # Ok::<(), screwbatch::Error>(())
/// ```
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
                Algorithm::Rnea => rnea(&model, q, &rows(batch.qd, i), &rows(batch.qdd_or_tau, i), gravity)
                    .as_slice()
                    .to_vec(),
                // nalgebra is column-major; M is symmetric, but write rows to be plain.
                Algorithm::Crba => crba(&model, q).transpose().as_slice().to_vec(),
                Algorithm::Aba => aba(&model, q, &rows(batch.qd, i), &rows(batch.qdd_or_tau, i), gravity)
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

/// A batch of a chain whose mimic joints are coupled (`θ = G q`), or that has branches
/// ([`Chain::branches`]), on any backend: `joints(part, algo, batch)` runs an algorithm on the
/// joints' values of one serial part (the chain or a branch, as [`Chain::joint_chain`]), and this
/// reduces each part to the coordinates, `τ = Gᵀ τ_θ`, `M = Gᵀ M_θ G`, and sums the parts:
/// `M = M_chain + Σ M_b`, `τ = τ_chain + Σ τ_b`. Forward dynamics then solves `M q̈ = τ − h`
/// with `h` the RNEA at `q̈ = 0`, by Cholesky in f64. A plain chain without branches runs
/// `joints` on the batch as it is.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::batch::run_coupled;
/// use screwbatch::dynamics::{Algorithm, Batch, Model, crba, run_cpu};
/// // The Panda to its left finger: the right finger (a branch) follows the same coordinate.
/// let arm = screwbatch::model::load("panda", Some("panda_leftfinger"))?;
/// assert_eq!(arm.branches().len(), 1);
/// let q = [0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5, 0.02];
/// let batch = Batch { q: &q, qd: &[], qdd_or_tau: &[] };
/// // Each serial part by the reference, reduced and summed: the tree's M.
/// let serial = |part: &screwbatch::Chain, algo, b: &Batch| run_cpu(&part.joint_chain(), algo, b, &Vector3::zeros());
/// let m = run_coupled(&arm, Algorithm::Crba, &batch, serial)?;
/// let want = crba(&Model::new(&arm), &q);
/// assert!(m.iter().zip(want.transpose().iter()).all(|(a, b)| (a - b).abs() < 1e-12));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn run_coupled(
    chain: &Chain,
    algo: Algorithm,
    batch: &Batch,
    joints: impl Fn(&Chain, Algorithm, &Batch) -> Result<Vec<f64>>,
) -> Result<Vec<f64>> {
    if !chain.is_coupled() && chain.branches().is_empty() {
        return joints(chain, algo, batch);
    }
    let n = batch.check(chain, algo)?;
    let dof = chain.dof();
    let parts: Vec<&Chain> = std::iter::once(chain).chain(chain.branches()).collect();
    // One part in the coordinates: `M` as dof x dof matrices, or `τ` as n x dof rows.
    let mass_of = |part: &Chain, q: &[f64]| -> Result<Vec<nalgebra::DMatrix<f64>>> {
        let links = part.chain_joints().len();
        let g = part.coupling_matrix();
        let m = joints(part, Algorithm::Crba, &Batch { q: &part.joint_rows(q), qd: &[], qdd_or_tau: &[] })?;
        let coupled = part.is_coupled();
        Ok(m.chunks_exact(links * links)
            .map(|m| {
                let m = nalgebra::DMatrix::from_row_slice(links, links, m);
                if coupled { g.transpose() * m * &g } else { m }
            })
            .collect())
    };
    let forces_of = |part: &Chain, x: &[f64]| -> Result<Vec<f64>> {
        let links = part.chain_joints().len();
        let (q, qd, x) = (part.joint_rows(batch.q), part.joint_rows(batch.qd), part.joint_rows(x));
        let tau = joints(part, Algorithm::Rnea, &Batch { q: &q, qd: &qd, qdd_or_tau: &x })?;
        Ok(tau.chunks_exact(links).flat_map(|t| part.gather_columns(t, 1)).collect())
    };
    let mass = || -> Result<Vec<nalgebra::DMatrix<f64>>> {
        let mut total = mass_of(parts[0], batch.q)?;
        for part in &parts[1..] {
            for (t, m) in total.iter_mut().zip(mass_of(part, batch.q)?) {
                *t += m;
            }
        }
        Ok(total)
    };
    let forces = |x: &[f64]| -> Result<Vec<f64>> {
        let mut total = forces_of(parts[0], x)?;
        for part in &parts[1..] {
            total.iter_mut().zip(forces_of(part, x)?).for_each(|(t, f)| *t += f);
        }
        Ok(total)
    };
    Ok(match algo {
        Algorithm::Rnea => forces(batch.qdd_or_tau)?,
        Algorithm::Crba => mass()?.iter().flat_map(|m| m.transpose().as_slice().to_vec()).collect(),
        Algorithm::Aba => {
            let h = forces(&vec![0.0; n * dof])?;
            let mut out = Vec::with_capacity(n * dof);
            for ((m, h), tau) in
                mass()?.into_iter().zip(h.chunks_exact(dof)).zip(batch.qdd_or_tau.chunks_exact(dof))
            {
                let rhs = nalgebra::DVector::from_iterator(dof, tau.iter().zip(h).map(|(t, h)| t - h));
                out.extend(m.cholesky().ok_or_else(|| massless(chain))?.solve(&rhs).iter());
            }
            out
        }
    })
}

/// ABA divides by each joint's articulated inertia about its axis; it is zero when nothing with
/// mass moves with the joint.
pub(crate) fn massless(chain: &Chain) -> Error {
    let names: Vec<&str> = chain
        .chain_joints()
        .iter()
        .zip(chain.link_inertias())
        .rev()
        .take_while(|(_, b)| b.mass == 0.0)
        .map(|(j, _)| j.name.as_str())
        .collect();
    Error::Massless { chain: chain.name().to_string(), joints: names.join(", ") }
}
