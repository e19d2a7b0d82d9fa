//! The roll swept by a last joint that turns the tool about its own z: one sample reaches the
//! whole arc of roll bins that its coordinate's range sweeps.

use crate::error::Result;
use crate::model::{Chain, JointKind};

/// The last joint of many arms (a Panda's, a UR's, an iiwa's flange) turns the tool about the
/// tool's own z axis, through the tool's origin: its body screw is `B_n = (±ẑ, 0)`, so
/// `T(q) = T(q with θ_n = 0) · Rot_z(±θ_n)` (the body form of (2.3),
/// `T = M e^{[B_1] θ_1} ··· e^{[B_n] θ_n}` with `B_i = Ad_{M⁻¹} S_i`). Its
/// coordinate then moves neither the tip's voxel nor its approach pixel, only the roll, by
/// exactly `gain · Δq` ([`Orientations::pixel_and_roll`](super::Orientations::pixel_and_roll)).
/// A sample then reaches the whole arc of rolls its coordinate's range sweeps: every cell a
/// sample of that coordinate would reach, and only those.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollSweep {
    /// The coordinate that drives the last joint, and no other.
    pub coordinate: usize,
    /// dRoll/dq: the coupling's multiplier times ±1 (the screw's z).
    pub gain: f64,
    /// The coordinate's sampling limits.
    pub lower: f64,
    pub upper: f64,
}

impl RollSweep {
    /// The sweep of `chain`'s last joint, where it turns the tool about its own z (to 1e-9) and
    /// its coordinate drives no other joint; `None` otherwise.
    ///
    /// ```
    /// use screwbatch::kinematics::capability::RollSweep;
    /// let panda = screwbatch::Chain::builtin("panda")?;
    /// let sweep = RollSweep::of(&panda)?.expect("the flange turns the hand about its z");
    /// assert_eq!((sweep.coordinate, sweep.gain), (6, 1.0));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn of(chain: &Chain) -> Result<Option<Self>> {
        let (Some(joint), Some(b), Some(coupling)) =
            (chain.chain_joints().last(), chain.body_screws().last(), chain.coupling().last())
        else {
            return Ok(None);
        };
        let c = coupling.coordinate;
        let sole = chain.coupling().iter().filter(|k| k.coordinate == c).count() == 1;
        let about_z = b.w.x.abs() < 1e-9 && b.w.y.abs() < 1e-9 && (b.w.z.abs() - 1.0).abs() < 1e-9;
        if joint.kind != JointKind::Revolute || !sole || !about_z || b.v.norm() > 1e-9 {
            return Ok(None);
        }
        let limits = chain.sampling_limits()?[c];
        let gain = coupling.multiplier * b.w.z.signum();
        Ok(Some(Self { coordinate: c, gain, lower: limits.lower, upper: limits.upper }))
    }

    /// The arc of rolls, relative to the sample's, that the coordinate sweeps from its value
    /// `q` across its range: `(min, max)` of `gain · (limit − q)`, and of 0 (the sample's own
    /// roll, where rounding put `q` a hair outside its limits).
    ///
    /// ```
    /// use screwbatch::kinematics::capability::RollSweep;
    /// let sweep = RollSweep::of(&screwbatch::Chain::builtin("panda")?)?.unwrap();
    /// let (lo, hi) = sweep.arc(0.0);
    /// assert!((lo - sweep.gain * sweep.lower).abs() < 1e-15 && (hi - sweep.gain * sweep.upper).abs() < 1e-15);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn arc(&self, q: f64) -> (f64, f64) {
        let (a, b) = (self.gain * (self.lower - q), self.gain * (self.upper - q));
        (a.min(b).min(0.0), a.max(b).max(0.0))
    }
}
