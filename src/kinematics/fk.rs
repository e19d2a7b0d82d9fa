//! Forward kinematics by Brockett's product of exponentials (section 2.1.2).

use crate::lie::{Pose, Twist};
use crate::model::Chain;

/// The tip pose by the space form of eq. (2.3):
/// `H_n^0(θ) = exp(S_1 θ_1) ··· exp(S_n θ_n) H_n^0(0)`.
///
/// `q` must have `chain.dof()` entries (see [`Chain::check_configuration`]).
#[doc(alias = "FKinSpace")]
pub fn fk_space(chain: &Chain, q: &[f64]) -> Pose {
    product_of_exponentials(chain.space_screws(), q) * *chain.home()
}

/// The tip pose by the body form: `H_n^0(θ) = H_n^0(0) exp(B_1 θ_1) ··· exp(B_n θ_n)`, with
/// `B_i = Ad_{M⁻¹} S_i` the joint axes in the tool frame.
#[doc(alias = "FKinBody")]
pub fn fk_body(chain: &Chain, q: &[f64]) -> Pose {
    *chain.home() * product_of_exponentials(chain.body_screws(), q)
}

/// Every joint frame's pose, `exp(S_1 θ_1) ··· exp(S_i θ_i) M_i`, then the tip's last.
pub fn fk_links(chain: &Chain, q: &[f64]) -> Vec<Pose> {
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
pub fn fk_links_body(chain: &Chain, q: &[f64]) -> Vec<Pose> {
    let mut poses: Vec<Pose> = chain
        .link_homes()
        .iter()
        .enumerate()
        .map(|(i, home)| {
            let inv = home.inverse();
            let axes: Vec<Twist> = chain.space_screws()[..=i].iter().map(|s| inv.act_twist(s)).collect();
            *home * product_of_exponentials(&axes, &q[..=i])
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
