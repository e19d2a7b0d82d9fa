//! The geometric Jacobians of a serial chain (section 2.2.1), in an explicit reference frame.

use nalgebra::DMatrix;

use super::fk::fk_space;
use crate::lie::{Pose, Twist};
use crate::model::Chain;

/// The frame in which a Jacobian expresses the tool's velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Frame {
    /// The space Jacobian (2.7): `θ̇ ↦ Ḣ H⁻¹`, the tool twist in base coordinates.
    /// Pinocchio's `WORLD`, with its row blocks swapped.
    Space,
    /// The body Jacobian `J_b = Ad_{H⁻¹} J_s`: `θ̇ ↦ H⁻¹ Ḣ`, the twist in tool coordinates.
    /// Pinocchio's `LOCAL`, with its row blocks swapped.
    Body,
    /// The tool origin's angular and linear velocity in base axes, `(ω_s, v_s + ω_s × p)`:
    /// Pinocchio's `LOCAL_WORLD_ALIGNED`, with its row blocks swapped.
    WorldAligned,
}

impl Frame {
    pub const ALL: [Frame; 3] = [Frame::Space, Frame::Body, Frame::WorldAligned];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Frame::Space => "space",
            Frame::Body => "body",
            Frame::WorldAligned => "world-aligned",
        }
    }
}

/// The 6×dof Jacobian of `chain` at `q` in `frame`, rows `(ω, v)`. Where mimic joints follow a
/// coordinate, its column gathers theirs: `J_q = J_θ G` ([`Chain::gather_columns`]).
#[doc(alias = "JacobianSpace")]
#[doc(alias = "JacobianBody")]
pub fn jacobian(chain: &Chain, q: &[f64], frame: Frame) -> DMatrix<f64> {
    let theta = &*chain.joint_values(q);
    let per_joint = match frame {
        Frame::Space => space(chain, theta),
        Frame::Body => body(chain, theta),
        Frame::WorldAligned => {
            // The body twist's two parts, each rotated to base axes: Ad of (R, 0).
            let rotation = Pose::new(fk_space(chain, q).r, Default::default());
            map_columns(&body(chain, theta), |t| rotation.act_twist(t))
        }
    };
    if !chain.is_coupled() {
        return per_joint;
    }
    DMatrix::from_column_slice(6, chain.dof(), &chain.gather_columns(per_joint.as_slice(), 6))
}

/// Space Jacobian, eq. (2.7): column i is `Ad_{exp(S_1 θ_1)···exp(S_{i−1} θ_{i−1})} S_i`.
fn space(chain: &Chain, q: &[f64]) -> DMatrix<f64> {
    let mut prefix = Pose::identity();
    let columns: Vec<Twist> = chain
        .space_screws()
        .iter()
        .zip(q)
        .map(|(s, &qi)| {
            let column = prefix.act_twist(s);
            prefix = prefix * Pose::exp(&(*s * qi));
            column
        })
        .collect();
    from_columns(&columns)
}

/// Body Jacobian, built from the tool-frame axes: column i is
/// `Ad_{(exp(B_{i+1} θ_{i+1})···exp(B_n θ_n))⁻¹} B_i`.
fn body(chain: &Chain, q: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let mut suffix_inv = Pose::identity();
    let mut columns = vec![Twist::zero(); n];
    for i in (0..n).rev() {
        let b = chain.body_screws()[i];
        columns[i] = suffix_inv.act_twist(&b);
        suffix_inv = suffix_inv * Pose::exp(&(b * -q[i]));
    }
    from_columns(&columns)
}

fn from_columns(columns: &[Twist]) -> DMatrix<f64> {
    DMatrix::from_fn(6, columns.len(), |r, c| columns[c].to_vector()[r])
}

fn map_columns(j: &DMatrix<f64>, f: impl Fn(&Twist) -> Twist) -> DMatrix<f64> {
    let columns: Vec<Twist> =
        (0..j.ncols()).map(|c| f(&Twist::from_vector(&j.column(c).fixed_rows::<6>(0).into()))).collect();
    from_columns(&columns)
}
