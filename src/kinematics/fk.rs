//! Forward kinematics by Brockett's product of exponentials (section 2.1.2).

use nalgebra::{Matrix3, Vector3};

use crate::lie::{Pose, Twist};
use crate::model::Chain;

/// The tip pose by the space form of eq. (2.3):
/// `H_n^0(θ) = exp(S_1 θ_1) ··· exp(S_n θ_n) H_n^0(0)`.
///
/// `q` must have `chain.dof()` entries (see [`Chain::check_configuration`]); mimic joints turn
/// by [`Chain::joint_values`].
///
/// The example of Modern Robotics' `FKinSpace`, with its published result (its third axis is a
/// screw of pitch 0.1, which the reference takes as it is):
/// ```
/// use nalgebra::{Matrix3, Matrix4, Vector3};
/// use screwbatch::kinematics::fk_space;
/// use screwbatch::model::{Joint, JointKind};
/// use screwbatch::{Chain, Pose, SpatialInertia, Twist};
/// use std::f64::consts::{FRAC_PI_2, PI};
/// let s = |x: [f64; 6]| Twist::new(Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5]));
/// let screws = vec![s([0.0, 0.0, 1.0, 4.0, 0.0, 0.0]), s([0.0, 0.0, 0.0, 0.0, 1.0, 0.0]), s([0.0, 0.0, -1.0, -6.0, 0.0, -0.1])];
/// let kinds = [JointKind::Revolute, JointKind::Prismatic, JointKind::Revolute];
/// let joints = kinds.iter().enumerate().map(|(i, &k)| Joint::new(&format!("j{i}"), k, None, &format!("l{i}"))).collect();
/// let m = Matrix4::new(-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 6.0, 0.0, 0.0, -1.0, 2.0, 0.0, 0.0, 0.0, 1.0);
/// let none = SpatialInertia::from_parts(0.0, Vector3::zeros(), Matrix3::zeros());
/// let homes = vec![Pose::identity(); 3]; // the links' frames: only the dynamics read them
/// let chain = Chain::new("mr".into(), "base".into(), "l2".into(), joints, screws, homes, Pose::from_matrix(&m), vec![none; 3]);
/// let h = fk_space(&chain, &[FRAC_PI_2, 3.0, PI]).to_matrix();
/// let want = Matrix4::new(0.0, 1.0, 0.0, -5.0, 1.0, 0.0, 0.0, 4.0, 0.0, 0.0, -1.0, 1.68584073, 0.0, 0.0, 0.0, 1.0);
/// assert!((h - want).abs().max() < 1e-8, "{h}");
/// ```
#[doc(alias = "FKinSpace")]
pub fn fk_space(chain: &Chain, q: &[f64]) -> Pose {
    product_of_exponentials(chain.space_screws(), &chain.joint_values(q)) * *chain.home()
}

/// The tip pose by the body form: `H_n^0(θ) = H_n^0(0) exp(B_1 θ_1) ··· exp(B_n θ_n)`, with
/// `B_i = Ad_{M⁻¹} S_i` the joint axes in the tool frame.
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::{fk_body, fk_space};
/// let panda = Chain::builtin("panda")?;
/// let q = [0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5];
/// assert!((fk_body(&panda, &q).to_matrix() - fk_space(&panda, &q).to_matrix()).amax() < 1e-14);
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[doc(alias = "FKinBody")]
pub fn fk_body(chain: &Chain, q: &[f64]) -> Pose {
    *chain.home() * product_of_exponentials(chain.body_screws(), &chain.joint_values(q))
}

/// Every joint frame's pose, `exp(S_1 θ_1) ··· exp(S_i θ_i) M_i`, then the tip's last: one per
/// joint on the chain ([`Chain::chain_joints`]).
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::{fk_links, fk_space};
/// let ur5e = Chain::builtin("ur5e")?;
/// let q = [0.3, -1.2, 1.4, -0.6, 1.1, 0.2];
/// let frames = fk_links(&ur5e, &q);
/// assert_eq!(frames.len(), 6 + 1); // each joint's frame, then the tip
/// assert_eq!(*frames.last().unwrap(), fk_space(&ur5e, &q));
/// // At zero, every frame is its home.
/// assert!(fk_links(&ur5e, &[0.0; 6])[..6].iter().zip(ur5e.link_homes()).all(|(a, b)| a == b));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn fk_links(chain: &Chain, q: &[f64]) -> Vec<Pose> {
    let q = &*chain.joint_values(q);
    let mut prefix = Pose::identity();
    let mut poses: Vec<Pose> = chain
        .space_screws()
        .iter()
        .zip(q)
        .zip(chain.link_homes())
        .map(|((s, &qi), home)| {
            prefix = prefix * Pose::exp(&(*s * qi));
            prefix * *home
        })
        .collect();
    poses.push(prefix * *chain.home());
    poses
}

/// Every joint frame's pose by the body form, `M_i exp(B^i_1 θ_1) ··· exp(B^i_i θ_i)` with
/// `B^i_k = Ad_{M_i⁻¹} S_k` the axes in joint frame i at zero; then the tip's, by [`fk_body`].
///
/// ```
/// use screwbatch::Chain;
/// use screwbatch::kinematics::{fk_links, fk_links_body};
/// let iiwa = Chain::builtin("iiwa14")?;
/// let q = [0.5, -0.3, 0.2, 1.1, -0.4, 0.9, 0.1];
/// for (a, b) in fk_links_body(&iiwa, &q).iter().zip(fk_links(&iiwa, &q)) {
///     assert!((a.to_matrix() - b.to_matrix()).amax() < 1e-14); // the body form agrees
/// }
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn fk_links_body(chain: &Chain, q: &[f64]) -> Vec<Pose> {
    let theta = chain.joint_values(q);
    let mut poses: Vec<Pose> = chain
        .link_homes()
        .iter()
        .enumerate()
        .map(|(i, home)| {
            let inv = home.inverse();
            let axes: Vec<Twist> = chain.space_screws()[..=i].iter().map(|s| inv.act_twist(s)).collect();
            *home * product_of_exponentials(&axes, &theta[..=i])
        })
        .collect();
    poses.push(fk_body(chain, q));
    poses
}

/// `exp(X_1 θ_1) ··· exp(X_n θ_n)`.
fn product_of_exponentials(screws: &[Twist], q: &[f64]) -> Pose {
    assert_eq!(screws.len(), q.len(), "configuration length must equal the chain's dof");
    screws.iter().zip(q).fold(Pose::identity(), |h, (s, &qi)| h * Pose::exp(&(*s * qi)))
}

/// The product of exponentials refactored about each joint's own axis, for the batched kernels.
///
/// Every joint screw is a z-screw seen from a constant frame: `S_j = Ad_{G_j} Z_j`, with
/// `Z_j = (ẑ, h_j ẑ)` for a revolute joint of pitch `h_j` and `(0, ẑ)` for a prismatic one. By
/// identity 2 of section 1.7, `exp(S_j θ) = G_j exp(Z_j θ) G_j⁻¹`, so eq. (2.3) becomes
/// `H(θ) = A_1 exp(Z_1 θ_1) A_2 exp(Z_2 θ_2) ··· A_n exp(Z_n θ_n) A_{n+1}`, with `A_1 = G_1`,
/// `A_j = G_{j−1}⁻¹ G_j` and `A_{n+1} = G_n⁻¹ M`. A factor `exp(Z θ)` is a turn about z, or a
/// slide along it: half the arithmetic of a general `exp`, and no `sin` of a norm. The running
/// product before joint j's factor is `exp(S_1 θ_1) ··· exp(S_{j−1} θ_{j−1}) G_j`, whose z axis
/// and origin give the space Jacobian's column j, eq. (2.7).
#[derive(Clone, Debug)]
pub struct ZFactors {
    /// `A_1 … A_{n+1}`.
    pub links: Vec<Pose>,
    /// Per joint: `Some(h)` for a revolute joint of pitch `h`, `None` for a prismatic one.
    pub pitch: Vec<Option<f64>>,
    /// `G_j⁻¹ M_j`: joint frame j ([`fk_links`]) is `··· A_j exp(Z_j θ_j) G_j⁻¹ M_j`.
    pub link_offsets: Vec<Pose>,
}

/// `x` as exactly 0 or ±1 where it is within 1e-12 of one: `cos(π/2)` is 6e-17 in f64, and as a
/// constant of an f32 kernel it would leave 1e-17-sized terms (and their products, down to
/// subnormals) where a URDF's quarter turn has none, and keep a compiler from dropping them.
/// For example `cos(π/2)` → 0, `−1 + 1e-16` → −1, 0.333 stays (tested below).
pub(crate) fn snapped(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        0.0
    } else if (x.abs() - 1.0).abs() < 1e-12 {
        x.signum()
    } else {
        x
    }
}

impl ZFactors {
    /// The factors of a chain whose screws have unit axes (as every [`Chain`] has), one per
    /// joint on the chain: they take the joint values `θ` ([`Chain::joint_values`]).
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::{ZFactors, fk_space};
    /// let panda = Chain::builtin("panda")?;
    /// let z = ZFactors::new(&panda);
    /// assert_eq!((z.links.len(), z.pitch.len()), (8, 7)); // A_1 … A_8, and every joint revolute:
    /// assert!(z.pitch.iter().all(|h| *h == Some(0.0)));
    /// let q = [0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5];
    /// assert!((z.tip(&q).to_matrix() - fk_space(&panda, &q).to_matrix()).amax() < 1e-14);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn new(chain: &Chain) -> Self {
        let n = chain.chain_joints().len();
        let mut previous = Pose::identity();
        let mut links = Vec::with_capacity(n + 1);
        let mut pitch = Vec::with_capacity(n);
        let mut link_offsets = Vec::with_capacity(n);
        for (s, m) in chain.space_screws().iter().zip(chain.link_homes()) {
            let (g, h) = axis_frame(s, m);
            links.push(previous.inverse() * g);
            pitch.push(h);
            link_offsets.push(g.inverse() * *m);
            previous = g;
        }
        links.push(previous.inverse() * *chain.home());
        Self { links, pitch, link_offsets }
    }

    /// Joint j's factor as `exp(Z_j θ) = Rot(z, turn θ) Trans(z, slide θ)`: `(1, h)` for a
    /// revolute joint of pitch h, `(0, 1)` for a prismatic one.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::ZFactors;
    /// let z = ZFactors::new(&Chain::builtin("panda")?);
    /// assert_eq!(z.turn_and_slide(0), (1.0, 0.0)); // a revolute joint of pitch 0: a pure turn
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn turn_and_slide(&self, j: usize) -> (f64, f64) {
        self.pitch[j].map_or((0.0, 1.0), |h| (1.0, h))
    }

    /// `exp(Z_j θ)`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::ZFactors;
    /// let z = ZFactors::new(&Chain::builtin("panda")?);
    /// let h = z.joint(0, std::f64::consts::FRAC_PI_2); // a quarter turn about z
    /// assert!((h.r * Vector3::x() - Vector3::y()).norm() < 1e-15 && h.p == Vector3::zeros());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn joint(&self, j: usize, theta: f64) -> Pose {
        let (turn, slide) = self.turn_and_slide(j);
        Pose::exp(&Twist::new(Vector3::z() * (turn * theta), Vector3::z() * (slide * theta)))
    }

    /// Every joint frame, then the tip, from the factors (as [`fk_links`]).
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::{ZFactors, fk_links};
    /// let ur5e = Chain::builtin("ur5e")?;
    /// let q = [0.3, -1.2, 1.4, -0.6, 1.1, 0.2];
    /// for (a, b) in ZFactors::new(&ur5e).links(&q).iter().zip(fk_links(&ur5e, &q)) {
    ///     assert!((a.to_matrix() - b.to_matrix()).amax() < 1e-14);
    /// }
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn links(&self, q: &[f64]) -> Vec<Pose> {
        assert_eq!(self.pitch.len(), q.len(), "configuration length must equal the chain's dof");
        let mut h = self.links[0];
        let mut poses = Vec::with_capacity(q.len() + 1);
        for (j, &qj) in q.iter().enumerate() {
            let turned = h * self.joint(j, qj);
            poses.push(turned * self.link_offsets[j]);
            h = turned * self.links[j + 1];
        }
        poses.push(h);
        poses
    }

    /// `H(θ)` from the factors, in f64: the identity that the batched kernels rely on.
    ///
    /// ```
    /// use screwbatch::Chain;
    /// use screwbatch::kinematics::{ZFactors, fk_space};
    /// let ur5e = Chain::builtin("ur5e")?;
    /// let at_zero = ZFactors::new(&ur5e).tip(&[0.0; 6]); // the home pose, to rounding
    /// assert!((at_zero.to_matrix() - ur5e.home().to_matrix()).amax() < 1e-15);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn tip(&self, q: &[f64]) -> Pose {
        *self.links(q).last().expect("the tip is always there")
    }
}

/// `(G, pitch)` with `S = Ad_G Z`, `pitch` as in [`ZFactors::pitch`]: G's z axis along the joint
/// axis, and G as near the joint's own frame `m` as that allows (its origin projected on the axis,
/// its x axis m's made perpendicular), so that `G = m` when m's z axis is the joint's, as URDF
/// chains commonly have it. The dynamics on the fast path express each link's inertia about G's
/// origin: one far from the link would cost f32 digits.
fn axis_frame(s: &Twist, m: &Pose) -> (Pose, Option<f64>) {
    let revolute = s.w.norm_squared() > 0.0;
    let z = if revolute { s.w.normalize() } else { s.v.normalize() };
    let (mx, my) = (m.r.column(0).into_owned(), m.r.column(1).into_owned());
    let seed = if mx.cross(&z).norm() > 0.1 { mx } else { my };
    let x = (seed - z * seed.dot(&z)).normalize();
    let r = Matrix3::from_columns(&[x, z.cross(&x), z]);
    if revolute {
        // v = q × ω + h ω for any point q on the axis; ω × v is the one nearest the base origin.
        let on_axis = z.cross(&s.v);
        let origin = on_axis + z * z.dot(&(m.p - on_axis));
        (Pose::new(r, origin), Some(z.dot(&s.v)))
    } else {
        (Pose::new(r, m.p), None)
    }
}

#[cfg(test)]
mod tests {
    use super::snapped;

    #[test]
    fn snapped_makes_quarter_turns_exact_and_leaves_the_rest() {
        assert_eq!(snapped(std::f64::consts::FRAC_PI_2.cos()), 0.0); // 6.1e-17
        assert_eq!(snapped(-std::f64::consts::FRAC_PI_2.cos()), 0.0);
        assert_eq!(snapped(-1.0 + 1e-16), -1.0);
        assert_eq!(snapped(1.0 - 2e-16), 1.0);
        for x in [0.333, -0.0825, 1e-11, 1.0 - 1e-11, std::f64::consts::FRAC_1_SQRT_2] {
            assert_eq!(snapped(x), x);
        }
    }
}
