//! A whole tree's kernels on the GPU against the f64 reference, on fresh batches at sizes that
//! divide neither the workgroup (64) nor a chunk: every frame's pose and Jacobian (in every
//! frame kind), RNEA and ABA with and without external wrenches, CRBA, in f32 and, where the
//! adapter has it, f64 (tests/common/trees.rs states the tolerances). In f32 the trees are
//! those of the Pinocchio fixtures but the humanoid (a free-floating quadruped, a hand, a dual
//! arm, a planar base with mimic joints) and built-ins on every base; in f64 Solo-12 (a free base,
//! whose ABA inverts a 6 × 6 D), the f64 kernels being the f32 ones' WGSL in the other scalar:
//! lavapipe takes some 30 s to compile each f64 kernel of a tree, against a second in f32, and
//! two trees in f64 took CI past twenty minutes here. The test context poisons its outputs with
//! NaN first.

mod common;

use common::trees::{Tolerances, check_dynamics, check_kinematics, trees};
use screwbatch::batch::{Backend, TreeRobot};
use screwbatch::gpu::Precision;
use screwbatch::model::{Base, Tree};

fn on_gpu(tree: &Tree, precision: Precision) -> Option<TreeRobot> {
    let context = common::gpu::shared()?.clone();
    Some(TreeRobot::new(tree, &Backend::Gpu { context, precision }).unwrap())
}

/// The most velocities of a tree checked here: G1 with its hands (47) is left to the reference
/// and the fast path (tests/trees.rs), as lavapipe takes minutes to compile its unrolled kernels
/// (14 s for its frame poses alone, cold), which took CI past twenty minutes.
const MOST_VELOCITIES: usize = 32;

/// Each precision with its trees: f32 on all but the largest, f64 (where the adapter has it) on
/// Solo-12.
fn cases() -> Vec<(Precision, Vec<Tree>)> {
    let f32_trees: Vec<Tree> = trees().into_iter().filter(|t| t.nv() <= MOST_VELOCITIES).collect();
    assert!(f32_trees.len() + 1 == trees().len(), "only G1 is past {MOST_VELOCITIES} velocities");
    let mut out = vec![(Precision::F32, f32_trees)];
    if common::gpu::context().is_some_and(common::gpu::has_f64) {
        let f64_trees = trees().into_iter().filter(|t| t.name() == "solo").collect::<Vec<_>>();
        assert_eq!(f64_trees.len(), 1, "Solo-12 is among the fixtures' trees");
        out.push((Precision::F64, f64_trees));
    }
    out
}

fn tolerances(precision: Precision, nv: usize) -> Tolerances {
    match precision {
        Precision::F32 => Tolerances::f32(nv),
        Precision::F64 => Tolerances::f64(),
    }
}

#[test]
fn frame_poses_and_jacobians_match_the_reference() {
    let mut rng = common::Rng::fresh("gpu_tree_kinematics");
    for (precision, trees) in cases() {
        for tree in trees {
            let Some(gpu) = on_gpu(&tree, precision) else { return };
            assert!(gpu.describe().starts_with("gpu ("), "{}", gpu.describe());
            check_kinematics(&gpu, &mut rng, &[1, 63, 130], tolerances(precision, tree.nv()));
        }
    }
}

#[test]
fn rnea_crba_and_aba_match_the_reference() {
    let mut rng = common::Rng::fresh("gpu_tree_dynamics");
    for (precision, trees) in cases() {
        for tree in trees {
            let Some(gpu) = on_gpu(&tree, precision) else { return };
            check_dynamics(&gpu, &mut rng, &[1, 65, 130], tolerances(precision, tree.nv()));
        }
    }
}

/// A batch longer than a chunk streams through several, each row in its place.
#[test]
fn a_batch_of_several_chunks_keeps_its_rows_in_place() {
    let Some(ctx) = common::gpu::new_context() else { return };
    let mut ctx = ctx;
    ctx.set_max_chunk_items(Some(50));
    let context = std::sync::Arc::new(ctx);
    let tree = Tree::builtin("panda", Base::Free).unwrap();
    let gpu = TreeRobot::new(&tree, &Backend::Gpu { context, precision: Precision::F32 }).unwrap();
    let mut rng = common::Rng::fresh("gpu_tree_chunks");
    check_kinematics(&gpu, &mut rng, &[173], Tolerances::f32(tree.nv()));
    check_dynamics(&gpu, &mut rng, &[121], Tolerances::f32(tree.nv()));
}

/// A tree larger than the kernels hold is refused by name, before anything runs.
#[test]
fn a_tree_too_large_for_the_gpu_is_refused_by_name() {
    let Some(context) = common::gpu::shared() else { return };
    let mut urdf = String::from("<robot name=\"centipede\"><link name=\"l0\"/>");
    for i in 1..=70 {
        urdf += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l0\"/><child link=\"l{i}\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
        );
    }
    urdf += "</robot>";
    let tree = Tree::from_urdf_str(&urdf, "centipede.urdf", Base::Free).unwrap();
    let backend = Backend::Gpu { context: context.clone(), precision: Precision::F32 };
    let e = TreeRobot::new(&tree, &backend).err().expect("refused").to_string();
    assert!(e.contains("'centipede' has 71 joints") && e.contains("64"), "{e}");
}
