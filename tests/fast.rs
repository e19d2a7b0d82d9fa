//! The fast f32 CPU path against the f64 reference, with the GPU's f32 tolerances: the
//! built-ins, random chains, and batch sizes that do not divide the block of 16 lanes or a task.

mod common;

use common::{Rng, max_abs_diff, random_chain};
use screwbatch::fast::{self, FastChain};
use screwbatch::gpu::kernels::pose_to_flat;
use screwbatch::kinematics::{Frame, fk_space, jacobian};
use screwbatch::{Chain, model};

fn check(chain: &Chain, q: &[f64], pose_tol: f64, jac_tol: f64) {
    let fc = FastChain::new(chain);
    let dof = chain.dof();
    let want: Vec<f64> = q.chunks_exact(dof).flat_map(|qi| pose_to_flat(&fk_space(chain, qi))).collect();
    let got = fast::fk(&fc, q);
    let err = max_abs_diff(&got, &want);
    assert!(err <= pose_tol, "{} fk, n={}: {err:e}", chain.name(), q.len() / dof);
    for frame in Frame::ALL {
        let got = fast::jacobian(&fc, q, frame);
        let want: Vec<f64> = q
            .chunks_exact(dof)
            .flat_map(|qi| {
                let mut v = pose_to_flat(&fk_space(chain, qi)).to_vec();
                v.extend_from_slice(jacobian(chain, qi, frame).as_slice());
                v
            })
            .collect();
        let err = max_abs_diff(&got, &want);
        assert!(err <= jac_tol, "{} {frame:?}, n={}: {err:e}", chain.name(), q.len() / dof);
    }
}

fn batch(rng: &mut Rng, chain: &Chain, n: usize) -> Vec<f64> {
    let limits = chain.sampling_limits();
    let edges = [
        vec![0.0; chain.dof()],
        limits.iter().map(|l| l.lower).collect(),
        limits.iter().map(|l| l.upper).collect(),
    ];
    edges.into_iter().chain(std::iter::repeat_with(|| rng.configuration(chain))).take(n).flatten().collect()
}

#[test]
fn builtins_at_awkward_sizes() {
    let mut rng = Rng::fresh("fast_builtins");
    for name in model::builtin::NAMES {
        let chain = model::load(name, None).unwrap();
        for n in [1, 15, 16, 17, 1023, 1025, 100_003] {
            let q = batch(&mut rng, &chain, n);
            check(&chain, &q, 5e-6, 1e-5);
        }
    }
}

#[test]
fn random_chains() {
    let mut rng = Rng::fresh("fast_random");
    for n in [1, 2, 3, 6, 9, 17, 32] {
        let chain = random_chain(&mut rng, n);
        let scale = (n as f64 / 7.0).max(1.0);
        let size = 33 + rng.below(200);
        let q = batch(&mut rng, &chain, size);
        check(&chain, &q, 5e-6 * scale, 1e-5 * scale);
    }
}

#[test]
fn empty_batch() {
    let fc = FastChain::new(&model::load("panda", None).unwrap());
    assert!(fast::fk(&fc, &[]).is_empty());
}
