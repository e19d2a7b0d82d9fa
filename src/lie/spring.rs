//! The geometric spatial spring of section 3.3.1: a potential energy of the relative pose of two
//! bodies, and the wrench it applies (eq. 3.15), with the variable spring of eqs. (3.18)–(3.19).
//!
//! The energy is Fasse's, which the text cites for (3.15): with `H_i^j = [[R, p], [0, 1]]` and
//! the co-stiffnesses `G_α = ½ tr(K_α) 1 − K_α`,
//!
//! `V(H) = −¼ tr(p̃ G_t p̃) − ¼ tr(p̃ R G_t Rᵀ p̃) + tr(G_o (1 − R)) + tr(G_c Rᵀ p̃)`
//!
//! so that `V(1) = 0`, and to second order about the identity `V ≈ ½ (θ, p)ᵀ [[K_o, K_c], [K_c,
//! K_t]] (θ, p)`: the three stiffnesses are the blocks of the spring's 6x6 stiffness at rest.
//! Eq. (3.15) is `−dV` along body i's twist (`tests/springs.rs` holds it so by finite
//! differences).

use nalgebra::{Matrix3, Vector3};

use super::se3::Pose;
use super::so3;
use super::twist::Twist;
use super::wrench::Wrench;

/// Why a spring's stiffnesses were refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpringError {
    #[error("{0} is not finite")]
    NonFinite(&'static str),
    #[error(
        "{0} is not symmetric (largest |K − Kᵀ| is {1:e}): eq. (3.15) is the spring's force only for symmetric stiffnesses"
    )]
    NotSymmetric(&'static str, f64),
}

/// A geometric spring between body i and body j, at rest where their frames coincide: its
/// rotational, translational and coupling stiffnesses `K_o`, `K_t`, `K_c` (section 3.3.1),
/// each symmetric, in the frames' common axes at rest (N·m/rad, N/m, N/rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub k_o: Matrix3<f64>,
    pub k_t: Matrix3<f64>,
    pub k_c: Matrix3<f64>,
}

/// The skew-symmetric part of `m` as a vector, `as(m)` of eq. (3.15) under (1.1)'s identification.
fn skew_part(m: &Matrix3<f64>) -> Vector3<f64> {
    so3::vee(&((m - m.transpose()) * 0.5))
}

impl Spring {
    /// A spring of the three stiffnesses; each must be finite and symmetric (to 1e-9 of its
    /// largest entry).
    ///
    /// ```
    /// use nalgebra::Matrix3;
    /// let k = Matrix3::identity();
    /// assert!(screwbatch::lie::Spring::new(k, k, Matrix3::zeros()).is_ok());
    /// let err = screwbatch::lie::Spring::new(k, k, Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    /// assert!(err.unwrap_err().to_string().starts_with("K_c is not symmetric"));
    /// ```
    pub fn new(k_o: Matrix3<f64>, k_t: Matrix3<f64>, k_c: Matrix3<f64>) -> Result<Self, SpringError> {
        for (name, k) in [("K_o", &k_o), ("K_t", &k_t), ("K_c", &k_c)] {
            if !k.iter().all(|x| x.is_finite()) {
                return Err(SpringError::NonFinite(name));
            }
            let asymmetry = (k - k.transpose()).amax();
            if asymmetry > 1e-9 * k.amax() {
                return Err(SpringError::NotSymmetric(name, asymmetry));
            }
        }
        Ok(Self { k_o, k_t, k_c })
    }

    /// `K_o = k_rot 1`, `K_t = k_trans 1`, no coupling.
    ///
    /// ```
    /// let s = screwbatch::lie::Spring::isotropic(2.0, 100.0);
    /// assert_eq!((s.k_o[(1, 1)], s.k_t[(2, 2)], s.k_c.amax()), (2.0, 100.0, 0.0));
    /// ```
    pub fn isotropic(k_rot: f64, k_trans: f64) -> Self {
        Self { k_o: Matrix3::identity() * k_rot, k_t: Matrix3::identity() * k_trans, k_c: Matrix3::zeros() }
    }

    /// The co-stiffness `G = ½ tr(K) 1 − K` (Fasse).
    ///
    /// ```
    /// let g = screwbatch::lie::Spring::co_stiffness(&(nalgebra::Matrix3::identity() * 4.0));
    /// assert_eq!(g, nalgebra::Matrix3::identity() * 2.0); // ½·12 − 4
    /// ```
    pub fn co_stiffness(k: &Matrix3<f64>) -> Matrix3<f64> {
        Matrix3::identity() * (0.5 * k.trace()) - k
    }

    /// The potential energy `V(H_i^j)` stored at the relative pose `h = H_i^j` (the module's
    /// formula): Hooke's `½ k |p|²` for `K_t = k 1`, and `k (1 − cos θ)` for `K_o = k 1`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, Twist, lie::Spring};
    /// let s = Spring::isotropic(3.0, 100.0);
    /// assert!((s.energy(&Pose::from_translation(Vector3::new(0.1, 0.0, 0.0))) - 0.5).abs() < 1e-12);
    /// let turn = Pose::exp(&Twist::new(Vector3::new(0.0, 0.0, 1.0), Vector3::zeros()));
    /// assert!((s.energy(&turn) - 3.0 * (1.0 - 1f64.cos())).abs() < 1e-12);
    /// assert_eq!(s.energy(&Pose::identity()), 0.0);
    /// ```
    pub fn energy(&self, h: &Pose) -> f64 {
        let (r, p) = (&h.r, so3::hat(&h.p));
        let (g_o, g_t, g_c) = self.co_stiffnesses();
        -0.25 * (p * g_t * p).trace() - 0.25 * (p * r * g_t * r.transpose() * p).trace()
            + (g_o * (Matrix3::identity() - r)).trace()
            + (g_c * r.transpose() * p).trace()
    }

    /// The wrench `W_i^i` that the spring applies to body i, in frame i, `(m, f)` order, at the
    /// relative pose `h = H_i^j` (eq. 3.15). Its power on body i's twist `T_i^{i,j}` is `−dV/dt`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, lie::Spring};
    /// // Stretched 0.1 m along x: pulled back by k·0.1 = 10 N, with no moment.
    /// let w = Spring::isotropic(3.0, 100.0).wrench(&Pose::from_translation(Vector3::new(0.1, 0.0, 0.0)));
    /// assert!((w.f - Vector3::new(-10.0, 0.0, 0.0)).norm() < 1e-12 && w.m.norm() < 1e-12);
    /// ```
    pub fn wrench(&self, h: &Pose) -> Wrench {
        let (r, rt, p) = (&h.r, h.r.transpose(), so3::hat(&h.p));
        let (g_o, g_t, g_c) = self.co_stiffnesses();
        let m = -2.0 * skew_part(&(g_o * r))
            - skew_part(&(g_t * rt * p * p * r))
            - 2.0 * skew_part(&(g_c * p * r));
        let f = -(rt * skew_part(&(g_t * p))) - skew_part(&(g_t * rt * p * r)) - 2.0 * skew_part(&(g_c * r));
        Wrench::new(m, f)
    }

    fn co_stiffnesses(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        (Self::co_stiffness(&self.k_o), Self::co_stiffness(&self.k_t), Self::co_stiffness(&self.k_c))
    }

    /// The variable spring of Fig. 3.7: the spring stores `V(H_i^j)` with `H_i^j = H_b^j H_i^b`,
    /// where body b moves against j through one port and the port `(T_i^{b,b}, W_{i,b}^b)`
    /// moves the spring's end i on b, and so its rest pose. Returns the wrenches that the two
    /// ports put into the spring (eq. 3.19), `W_{b,j}^j` in frame j and `W_{i,b}^b` in frame b:
    /// the spring's power is `dV/dt = W_{b,j}^j · T_b^{j,j} + W_{i,b}^b · T_i^{b,b}`, with the
    /// twists of [`Spring::variable_twist`].
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, lie::Spring};
    /// // The rest end i moved 0.1 m along b's x: the spring pulls the port back, and b with it.
    /// let s = Spring::isotropic(1.0, 100.0);
    /// let (w_b, w_var) = s.variable_port_wrenches(&Pose::identity(), &Pose::from_translation(Vector3::x() * 0.1));
    /// assert!((w_var.f - Vector3::new(10.0, 0.0, 0.0)).norm() < 1e-12); // dV/dx = k x, into the spring
    /// assert!((w_b.f - w_var.f).norm() < 1e-12);
    /// ```
    pub fn variable_port_wrenches(&self, h_b_j: &Pose, h_i_b: &Pose) -> (Wrench, Wrench) {
        let h_i_j = *h_b_j * *h_i_b;
        // The wrench on the spring at i, in frame i: minus the spring's wrench on i.
        let into = -self.wrench(&h_i_j);
        (h_i_j.act_wrench(&into), h_i_b.act_wrench(&into))
    }

    /// The twist of the spring's end i against j, in frame j (eq. 3.18), from body b's twist
    /// against j in j and the variable port's twist of i against b in b:
    /// `T_i^{j,j} = T_b^{j,j} + Ad_{H_b^j} T_i^{b,b}`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::{Pose, Twist, lie::Spring};
    /// // b a quarter turn about z from j: the port's x is j's y.
    /// let h_b_j = Pose::exp(&Twist::new(Vector3::z() * std::f64::consts::FRAC_PI_2, Vector3::zeros()));
    /// let t = Spring::variable_twist(&h_b_j, &Twist::zero(), &Twist::new(Vector3::zeros(), Vector3::x()));
    /// assert!((t.v - Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn variable_twist(h_b_j: &Pose, t_b: &Twist, t_var: &Twist) -> Twist {
        let moved = h_b_j.act_twist(t_var);
        Twist::new(t_b.w + moved.w, t_b.v + moved.v)
    }
}
