//! A tree's mass matrix factored along its branches: `M = Lᵀ D L` with `L` unit lower
//! triangular, whose row `k` is nonzero only at the velocities above `k` (Featherstone's LTDL,
//! *Rigid Body Dynamics Algorithms* §6.5). Two velocities on different branches couple no body,
//! so `M` is zero between them, and the factorization costs `Σ_k d_k²` (`d_k` the velocities above
//! `k`) instead of dense Cholesky's `nv³ / 6`: on TALOS (38 velocities, its legs, arms and grippers
//! branching from the torso) a few times fewer operations.
//!
//! A mimic joint moves with its master's velocity, so that velocity couples the bodies below the
//! mimic too, wherever it stands: the order of elimination is then the elimination tree of `M`'s
//! pattern (each velocity's parent the first of its remaining neighbours to be eliminated after
//! it), which is the velocities' own tree where nothing mimics across branches, and takes the
//! fill-in of a mimic across branches into account otherwise.

use crate::model::Tree;

/// The order in which a tree's mass matrix is factored: each velocity's parent in the
/// elimination tree of `M`'s pattern (velocities before their children, as [`Tree::nv`] orders
/// them).
#[derive(Clone, Debug, PartialEq)]
pub struct Branches {
    parent: Vec<Option<usize>>,
    /// Each velocity's chain of parents, nearest first, one after another (`chains[at[k]..at[k
    /// + 1]]`): the factorization's loops run over these, not by chasing `parent` entry by entry.
    chains: Vec<usize>,
    at: Vec<usize>,
}

/// Below it (relative to `M`'s largest diagonal entry), a pivot of `D` is taken as zero: the
/// mass matrix is singular there (the rule of the dense solve it replaces).
const SINGULAR: f64 = 1e-12;

impl Branches {
    /// The elimination tree of `tree`'s mass matrix: velocities `i` and `j` are coupled where a
    /// body moves with both (a joint on the path to it drives each, or a mimic of it does).
    ///
    /// ```
    /// use screwbatch::dynamics::ltdl::Branches;
    /// use screwbatch::model::{Base, Tree};
    /// // A serial arm on a fixed base: each velocity's parent is the one before it.
    /// let b = Branches::of(&Tree::builtin("ur5e", Base::Fixed)?);
    /// assert_eq!(b.parents(), &[None, Some(0), Some(1), Some(2), Some(3), Some(4)]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn of(tree: &Tree) -> Self {
        let nv = tree.nv();
        let mut pattern = vec![vec![false; nv]; nv];
        for b in 0..tree.joints().len() {
            let moving: Vec<usize> =
                tree.path(Some(b)).into_iter().flat_map(|j| tree.columns(j).map(|(_, k, _)| k)).collect();
            for &i in &moving {
                for &j in &moving {
                    pattern[i][j] = true;
                }
            }
        }
        Self::from_pattern(pattern)
    }

    /// The elimination tree of a symmetric pattern (`pattern[i][j]`: `M_ij` may be nonzero),
    /// eliminating the last velocity first: eliminating `k` joins its remaining neighbours, and
    /// its parent is the last of them.
    pub fn from_pattern(mut pattern: Vec<Vec<bool>>) -> Self {
        let nv = pattern.len();
        let mut parent = vec![None; nv];
        for k in (0..nv).rev() {
            let neighbours: Vec<usize> = (0..k).filter(|&i| pattern[k][i]).collect();
            for &i in &neighbours {
                for &j in &neighbours {
                    pattern[i][j] = true;
                }
            }
            parent[k] = neighbours.last().copied();
        }
        let (mut chains, mut at) = (Vec::new(), vec![0]);
        for k in 0..nv {
            let mut i = parent[k];
            while let Some(p) = i {
                chains.push(p);
                i = parent[p];
            }
            at.push(chains.len());
        }
        Self { parent, chains, at }
    }

    pub fn parents(&self) -> &[Option<usize>] {
        &self.parent
    }

    /// Solves `M x = b` in place: `m` (`nv × nv`, row-major, symmetric; its lower triangle is
    /// read and overwritten by `L` and `D`) and `b` (overwritten by `x`). False, with `b` left
    /// undefined, where `M` is singular: a pivot of `D` at or below 1e-12 of `M`'s largest
    /// diagonal entry, or not finite.
    ///
    /// ```
    /// use screwbatch::dynamics::ltdl::Branches;
    /// // Velocities 1 and 2 on two branches from velocity 0: M is zero between them.
    /// let b = Branches::from_pattern(vec![
    ///     vec![true, true, true], vec![true, true, false], vec![true, false, true]]);
    /// assert_eq!(b.parents(), &[None, Some(0), Some(0)]);
    /// let mut m = [4.0, 1.0, 1.0, 1.0, 2.0, 0.0, 1.0, 0.0, 3.0];
    /// let mut x = [6.0, 3.0, 4.0]; // M (1, 1, 1)
    /// assert!(b.solve(&mut m, &mut x));
    /// assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-14));
    /// ```
    pub fn solve(&self, m: &mut [f64], b: &mut [f64]) -> bool {
        let nv = self.parent.len();
        debug_assert!(m.len() == nv * nv && b.len() == nv);
        let largest = (0..nv).map(|k| m[k * nv + k]).fold(0.0, f64::max);
        // M = Lᵀ D L, the last velocity first (RBDA Table 6.3): row k's entries left of the
        // diagonal lie on its chain of parents, and the chain of its parent `ii` is the rest of
        // k's chain from `ii` on.
        for k in (0..nv).rev() {
            let d = m[k * nv + k];
            if !(d > SINGULAR * largest) || !d.is_finite() {
                return false;
            }
            let chain = &self.chains[self.at[k]..self.at[k + 1]];
            let (above, below) = m.split_at_mut(k * nv);
            let row_k = &mut below[..nv];
            for (c, &ii) in chain.iter().enumerate() {
                let a = row_k[ii] / d;
                let row_ii = &mut above[ii * nv..(ii + 1) * nv];
                for &jj in std::iter::once(&ii).chain(&chain[c + 1..]) {
                    row_ii[jj] -= a * row_k[jj];
                }
                row_k[ii] = a;
            }
        }
        // x = L⁻¹ D⁻¹ L⁻ᵀ b (RBDA Table 6.4).
        for i in (0..nv).rev() {
            let bi = b[i];
            for &jj in &self.chains[self.at[i]..self.at[i + 1]] {
                b[jj] -= m[i * nv + jj] * bi;
            }
        }
        for i in 0..nv {
            b[i] /= m[i * nv + i];
        }
        for i in 0..nv {
            let sum: f64 =
                self.chains[self.at[i]..self.at[i + 1]].iter().map(|&jj| m[i * nv + jj] * b[jj]).sum();
            b[i] -= sum;
        }
        b.iter().all(|x| x.is_finite())
    }
}
