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
    assert!(fast::fk::<f64>(&fc, &[]).is_empty());
}

#[test]
fn workspace_measures_do_not_depend_on_their_lane_group() {
    use screwbatch::fast::measures::{LANES, measures, measures_lanes};
    let mut rng = common::Rng::fresh("fast_measures_lanes");
    for dof in [1, 2, 3, 6, 7, 9] {
        let chain = common::random_chain(&mut rng, dof);
        let fc = screwbatch::fast::FastChain::new(&chain);
        for count in [1, 5, LANES] {
            let q: Vec<f64> = (0..count).flat_map(|_| rng.configuration(&chain)).collect();
            let out = screwbatch::fast::jacobian(&fc, &q, screwbatch::Frame::WorldAligned);
            let stride = 12 + 6 * dof;
            let columns: Vec<&[f64]> = out.chunks_exact(stride).map(|x| &x[12..]).collect();
            let lanes = measures_lanes(&columns, dof);
            assert_eq!(lanes.len(), count);
            // Alone, or among others in a group of 8, a configuration gets the same measures to
            // the bit (lanes do not mix); and they match the reference's SVD to f32 accuracy.
            for ((c, m), qi) in columns.iter().zip(&lanes).zip(q.chunks_exact(dof)) {
                assert_eq!(m.to_array(), measures(c, dof).to_array(), "{dof} joints, {count} in the group");
                let j = screwbatch::kinematics::jacobian(&chain, qi, screwbatch::Frame::WorldAligned);
                let reference = screwbatch::kinematics::measures(&j).to_array();
                for (a, b) in m.to_array().iter().zip(reference) {
                    assert!((a - b).abs() <= 2e-5 * (1.0 + b.abs()), "{dof} joints: {a} vs {b}");
                }
            }
        }
    }
}
