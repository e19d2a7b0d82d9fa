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
    ///
    /// ```
    /// use screwbatch::Frame;
    /// assert_eq!(Frame::ALL.map(Frame::name), ["space", "body", "world-aligned"]);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Frame::Space => "space",
            Frame::Body => "body",
            Frame::WorldAligned => "world-aligned",
        }
    }
}

crate::names::named!(Frame, "frames", "frame", aliases = Frame::aliases);
impl Frame {
    /// Python took "world_aligned" (a keyword's spelling) too.
    fn aliases(self) -> &'static [&'static str] {
        match self {
            Frame::WorldAligned => &["world_aligned"],
            _ => &[],
        }
    }
}

/// The 6×dof Jacobian of `chain` at `q` in `frame`, rows `(ω, v)`. Where mimic joints follow a
/// coordinate, its column gathers theirs: `J_q = J_θ G` ([`Chain::gather_columns`]).
///
/// The examples of Modern Robotics' `JacobianSpace` and `JacobianBody` (the same four screw
/// axes, as `S_i` and as `B_i`: with the tool's home at the base frame, `B_i = S_i`), with their
/// published results:
/// ```
/// use nalgebra::{DMatrix, Matrix3, Vector3};
/// use screwbatch::kinematics::{Frame, jacobian};
/// use screwbatch::model::{Joint, JointKind};
/// use screwbatch::{Chain, Pose, SpatialInertia, Twist};
/// let s = |x: [f64; 6]| Twist::new(Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5]));
/// let screws = vec![
///     s([0.0, 0.0, 1.0, 0.0, 0.2, 0.2]),
///     s([1.0, 0.0, 0.0, 2.0, 0.0, 3.0]),
///     s([0.0, 1.0, 0.0, 0.0, 2.0, 1.0]),
///     s([1.0, 0.0, 0.0, 0.2, 0.3, 0.4]),
/// ];
/// let joints = (0..4).map(|i| Joint::new(&format!("j{i}"), JointKind::Revolute, None, &format!("l{i}"))).collect();
/// let none = SpatialInertia::from_parts(0.0, Vector3::zeros(), Matrix3::zeros());
/// let (homes, inertias) = (vec![Pose::identity(); 4], vec![none; 4]);
/// let chain = Chain::new("mr".into(), "base".into(), "l3".into(), joints, screws, homes, Pose::identity(), inertias);
/// let q = [0.2, 1.1, 0.1, 1.2];
/// #[rustfmt::skip]
/// let space = DMatrix::from_row_slice(6, 4, &[
///     0.0, 0.98006658, -0.09011564, 0.95749426,
///     0.0, 0.19866933, 0.4445544, 0.28487557,
///     1.0, 0.0, 0.89120736, -0.04528405,
///     0.0, 1.95218638, -2.21635216, -0.51161537,
///     0.2, 0.43654132, -2.43712573, 2.77535713,
///     0.2, 2.96026613, 3.23573065, 2.22512443,
/// ]);
/// #[rustfmt::skip]
/// let body = DMatrix::from_row_slice(6, 4, &[
///     -0.04528405, 0.99500417, 0.0, 1.0,
///     0.74359313, 0.09304865, 0.36235775, 0.0,
///     -0.66709716, 0.03617541, -0.93203909, 0.0,
///     2.32586047, 1.66809, 0.56410831, 0.2,
///     -1.44321167, 2.94561275, 1.43306521, 0.3,
///     -2.06639565, 1.82881722, -1.58868628, 0.4,
/// ]);
/// assert!((jacobian(&chain, &q, Frame::Space) - space).amax() < 1e-7);
/// assert!((jacobian(&chain, &q, Frame::Body) - body).amax() < 1e-7);
/// ```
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

/// The tool's acceleration at `q̈ = 0`, `J̇ q̇` of the world-aligned Jacobian: `(ω̇, p̈)` of the
/// tool origin in base axes, the term that the constrained dynamics' `A q̈ + Z J̇ q̇ = 0` needs.
/// From the space twists of the joints, `V_i = S_i(θ) θ̇_i` (2.7): the space twist's derivative
/// is `Σ_i [V_{<i}, V_i]` (each joint's screw moves with the twist of the joints before it), and
/// the origin `p` moving at `ṗ = v + ω × p` has `p̈ = v̇ + ω̇ × p + ω × ṗ`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::kinematics::jacobian::world_aligned_bias;
/// use screwbatch::model::{Joint, JointKind};
/// use screwbatch::{Chain, Pose, SpatialInertia, Twist};
/// // A planar arm of two unit links about z, straight along x, turning at 1 rad/s in its first
/// // joint alone: the tip at 2 m feels the centripetal 2 m/s² towards the base.
/// let screws = vec![Twist::revolute(&Vector3::z(), &Vector3::zeros()), Twist::revolute(&Vector3::z(), &Vector3::x())];
/// let joints = (0..2).map(|i| Joint::new(&format!("j{i}"), JointKind::Revolute, None, &format!("l{i}"))).collect();
/// let none = SpatialInertia::from_parts(0.0, Vector3::zeros(), Matrix3::zeros());
/// let tip = Pose::from_translation(Vector3::new(2.0, 0.0, 0.0));
/// let chain = Chain::new("planar".into(), "base".into(), "l1".into(), joints, screws, vec![tip; 2], tip, vec![none; 2]);
/// let a = world_aligned_bias(&chain, &[0.0, 0.0], &[1.0, 0.0]);
/// assert!((a.v - Vector3::new(-2.0, 0.0, 0.0)).norm() < 1e-12 && a.w.norm() == 0.0);
/// ```
pub fn world_aligned_bias(chain: &Chain, q: &[f64], qd: &[f64]) -> Twist {
    let (theta, theta_d) = (chain.joint_values(q), chain.joint_values(qd));
    let mut prefix = Pose::identity();
    // The space twist of the joints so far, and its derivative at θ̈ = 0.
    let (mut v, mut v_dot) = (Twist::zero(), Twist::zero());
    for ((s, &t), &t_d) in chain.space_screws().iter().zip(theta.iter()).zip(theta_d.iter()) {
        let joint = prefix.act_twist(s) * t_d;
        v_dot = v_dot + v.bracket(&joint);
        v = v + joint;
        prefix = prefix * Pose::exp(&(*s * t));
    }
    let p = fk_space(chain, q).p;
    let p_dot = v.v + v.w.cross(&p);
    Twist::new(v_dot.w, v_dot.v + v_dot.w.cross(&p) + v.w.cross(&p_dot))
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
