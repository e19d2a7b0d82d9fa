//! A whole tree on a backend: the poses and Jacobians of any frames, computed once per
//! configuration over the tree, and the tree's dynamics on its base, with their inputs checked.

use nalgebra::{Vector3, Vector6};
use rayon::prelude::*;

use super::{Backend, FrameJacobians, FramePoses, Joints, Matrices};
use crate::dynamics::Algorithm;
use crate::dynamics::tree as dynamics;
use crate::error::{Error, Result};
use crate::fast::tree::FastTree;
use crate::kinematics::Frame;
use crate::kinematics::tree::{frame_jacobian, frame_pose};
use crate::layout::Real;
use crate::lie::Wrench;
use crate::model::Tree;

/// A [`Tree`] on a backend. Its configurations have [`Tree::nq`] values per row and its
/// velocities, accelerations and forces [`Tree::nv`]; external wrenches are `(n, links, 6)`,
/// one `(m, f)` per link of [`Tree::frames`] in that link's frame.
///
/// On [`Backend::Reference`] every kernel is the f64 reference, on every core. On
/// [`Backend::Fast`] the frame poses, frame Jacobians and dynamics run in f32 across SIMD lanes
/// ([`crate::fast`]); on the GPU in WGSL, in its precision ([`crate::gpu::tree`]). ABA on a tree
/// with mimic joints is `M v̇ = τ − h` there, `M` and `h` from the backend's kernels, solved on
/// the host in f64 ([`TreeRobot::describe`] says so).
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::batch::{Backend, Joints, TreeRobot};
/// use screwbatch::model::{Base, Tree};
/// let tree = Tree::builtin("panda", Base::Free)?;
/// let robot = TreeRobot::new(&tree, &Backend::Reference)?;
/// let q = Joints::new([tree.neutral(), tree.random(0, 1)?].concat(), tree.nq())?;
/// let fingers = tree.select_frames("panda_leftfinger,panda_rightfinger")?;
/// assert_eq!(robot.fk(&q, &fingers)?.shape(), [2, 2, 4, 4]);
/// let zero = Joints::zeros(2, tree.nv());
/// let tau = robot.rnea(&q, &zero, &zero, &Vector3::new(0.0, 0.0, -9.81), None)?;
/// assert_eq!(tau.shape(), [2, 14]); // the base's wrench (6), then the joints' torques
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub struct TreeRobot {
    tree: Tree,
    /// The fast path's constants, on [`Backend::Fast`].
    fast: Option<FastTree>,
    /// The GPU and the tree's constants for it, on [`Backend::Gpu`].
    #[cfg(feature = "gpu")]
    gpu: Option<(super::backend::GpuHandle, crate::gpu::tree::GpuTree)>,
}

impl TreeRobot {
    /// The tree's kernels on `backend`. In f32 (the fast path, the GPU in f32) a tree whose
    /// constants f32 cannot hold is refused by name; on the GPU, a tree larger than its kernels
    /// hold ([`crate::gpu::tree::MAX_TREE_JOINTS`]).
    pub fn new(tree: &Tree, backend: &Backend) -> Result<Self> {
        let bare = || Self {
            tree: tree.clone(),
            fast: None,
            #[cfg(feature = "gpu")]
            gpu: None,
        };
        match backend {
            Backend::Reference => Ok(bare()),
            Backend::Fast => {
                check_f32(tree)?;
                Ok(Self { fast: Some(FastTree::new(tree)), ..bare() })
            }
            #[cfg(feature = "gpu")]
            Backend::Gpu { context, precision } => {
                if *precision == crate::layout::Precision::F32 {
                    check_f32(tree)?;
                }
                let gpu = crate::gpu::tree::GpuTree::new(context, tree, *precision)?;
                Ok(Self { gpu: Some((context.clone(), gpu)), ..bare() })
            }
        }
    }

    /// The GPU's context and the tree's constants there, on the GPU.
    #[cfg(feature = "gpu")]
    fn on_gpu(&self) -> Option<(&crate::gpu::GpuContext, &crate::gpu::tree::GpuTree)> {
        self.gpu.as_ref().map(|(c, g)| (&**c, g))
    }

    /// Whether the kernels compute in f32 (the fast path, or the GPU in f32): their inputs are
    /// then held within [`super::F32_RANGE`].
    fn in_f32(&self) -> bool {
        #[cfg(feature = "gpu")]
        if let Some((_, g)) = self.on_gpu() {
            return g.precision() == crate::layout::Precision::F32;
        }
        self.fast.is_some()
    }

    pub fn tree(&self) -> &Tree {
        &self.tree
    }

    /// Where the kernels run: "cpu-ref (f64 reference, 2 threads)", "cpu (f32 avx512, 2
    /// threads)", or, on a tree with mimic joints, "cpu (…); ABA (mimic joints): M v̇ = τ − h, …".
    pub fn describe(&self) -> String {
        #[cfg(feature = "gpu")]
        if let Some((context, g)) = &self.gpu {
            let here = Backend::Gpu { context: context.clone(), precision: g.precision() }.describe();
            if g.is_coupled() {
                return format!(
                    "{here}; ABA (mimic joints): M v̇ = τ − h, M and h on the GPU in {}, solved on the CPU",
                    g.precision().name()
                );
            }
            return here;
        }
        match &self.fast {
            None => Backend::Reference.describe(),
            Some(fast) if fast.is_coupled() => {
                format!(
                    "{}; ABA (mimic joints): M v̇ = τ − h, M and h in f32 lanes, solved on the host",
                    crate::fast::describe()
                )
            }
            Some(_) => crate::fast::describe(),
        }
    }

    /// The world poses `(n, frames, 4, 4)` of `frames` (indices into [`Tree::frames`], from
    /// [`Tree::select_frames`]).
    pub fn fk<T: Real>(&self, q: &Joints<T>, frames: &[usize]) -> Result<FramePoses<T>> {
        self.check_size(q, 16 * frames.len())?;
        let mut out = FramePoses::zeros(q.len(), frames.len());
        self.fk_into(q, frames, &mut out)?;
        Ok(out)
    }

    /// [`Self::fk`] into `out`, a caller's `(n, frames, 4, 4)` batch reused from call to call:
    /// nothing is allocated.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, FramePoses, Joints, TreeRobot};
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Free)?;
    /// let robot = TreeRobot::new(&tree, &Backend::Fast)?;
    /// let (q, frames) = (Joints::new(tree.random(0, 3)?, tree.nq())?, tree.select_frames("all")?);
    /// let mut poses = FramePoses::zeros(1, frames.len());
    /// robot.fk_into(&q, &frames, &mut poses)?;
    /// assert_eq!(poses, robot.fk(&q, &frames)?);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn fk_into<T: Real>(&self, q: &Joints<T>, frames: &[usize], out: &mut FramePoses<T>) -> Result<()> {
        self.check_q(q)?;
        self.check_frames(frames)?;
        check_shape("out", &out.shape(), &[q.len(), frames.len(), 4, 4])?;
        if self.in_f32() {
            self.check_f32_range(q)?;
        }
        if let Some(fast) = &self.fast {
            // Finite: the constants were checked ([`check_f32`]), and q is within F32_RANGE.
            crate::fast::tree::frame_poses_into(fast, q.as_slice(), frames, out.as_mut_slice());
            return Ok(());
        }
        #[cfg(feature = "gpu")]
        if let Some((ctx, g)) = self.on_gpu() {
            g.fk(ctx, q.as_slice(), frames, out.as_mut_slice())?;
            return self.check_results(out.as_slice(), frames, 16, "pose");
        }
        let tree = &self.tree;
        out.as_mut_slice()
            .par_chunks_exact_mut(16 * frames.len().max(1))
            .zip(q.as_slice().par_chunks_exact(tree.nq()))
            .for_each(|(o, q)| {
                let bodies = tree.placements(&widen(q));
                for (o, &f) in o.chunks_exact_mut(16).zip(frames) {
                    write_pose(&frame_pose(tree, &bodies, f), o);
                }
            });
        self.check_results(out.as_slice(), frames, 16, "pose")
    }

    /// The poses of `frames` and their Jacobians `(n, frames, 6, nv)` in `frame`.
    pub fn jacobian<T: Real>(
        &self,
        q: &Joints<T>,
        frames: &[usize],
        frame: Frame,
    ) -> Result<(FramePoses<T>, FrameJacobians<T>)> {
        let nv = self.tree.nv();
        self.check_size(q, frames.len() * (16 + 6 * nv))?;
        let (mut poses, mut jacobians) =
            (FramePoses::zeros(q.len(), frames.len()), FrameJacobians::zeros(q.len(), frames.len(), nv));
        self.jacobian_into(q, frames, frame, &mut poses, &mut jacobians)?;
        Ok((poses, jacobians))
    }

    /// [`Self::jacobian`] into the caller's batches, `(n, frames, 4, 4)` and `(n, frames, 6,
    /// nv)`, as [`Self::fk_into`].
    ///
    /// ```
    /// use screwbatch::batch::{Backend, FrameJacobians, FramePoses, Joints, TreeRobot};
    /// use screwbatch::kinematics::Frame;
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Free)?;
    /// let robot = TreeRobot::new(&tree, &Backend::Reference)?;
    /// let q = Joints::new([tree.random(0, 0)?, tree.random(0, 1)?].concat(), tree.nq())?;
    /// let tool = tree.select_frames("tool0")?;
    /// let (mut poses, mut j) = (FramePoses::zeros(2, 1), FrameJacobians::zeros(2, 1, tree.nv()));
    /// robot.jacobian_into(&q, &tool, Frame::Body, &mut poses, &mut j)?;
    /// assert_eq!((poses, j), robot.jacobian(&q, &tool, Frame::Body)?);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn jacobian_into<T: Real>(
        &self,
        q: &Joints<T>,
        frames: &[usize],
        frame: Frame,
        poses: &mut FramePoses<T>,
        jacobians: &mut FrameJacobians<T>,
    ) -> Result<()> {
        self.check_q(q)?;
        self.check_frames(frames)?;
        check_shape("poses", &poses.shape(), &[q.len(), frames.len(), 4, 4])?;
        let nv = self.tree.nv();
        check_shape("jacobians", &jacobians.shape(), &[q.len(), frames.len(), 6, nv])?;
        if self.in_f32() {
            self.check_f32_range(q)?;
        }
        if let Some(fast) = &self.fast {
            let (p, j) = (poses.as_mut_slice(), jacobians.as_mut_slice());
            crate::fast::tree::frame_jacobians_into(fast, q.as_slice(), frames, frame, p, j);
            return Ok(());
        }
        #[cfg(feature = "gpu")]
        if let Some((ctx, g)) = self.on_gpu() {
            g.jacobian(ctx, q.as_slice(), frames, frame, poses.as_mut_slice(), jacobians.as_mut_slice())?;
            self.check_results(poses.as_slice(), frames, 16, "pose")?;
            return self.check_results(jacobians.as_slice(), frames, 6 * nv, "Jacobian");
        }
        let tree = &self.tree;
        let f = frames.len().max(1);
        poses
            .as_mut_slice()
            .par_chunks_exact_mut(16 * f)
            .zip(jacobians.as_mut_slice().par_chunks_exact_mut(6 * nv * f))
            .zip(q.as_slice().par_chunks_exact(tree.nq()))
            .for_each(|((p, j), q)| {
                let bodies = tree.placements(&widen(q));
                for ((p, j), &at) in p.chunks_exact_mut(16).zip(j.chunks_exact_mut(6 * nv)).zip(frames) {
                    write_pose(&frame_pose(tree, &bodies, at), p);
                    let m = frame_jacobian(tree, &bodies, at, frame);
                    for (r, row) in j.chunks_exact_mut(nv).enumerate() {
                        for (c, x) in row.iter_mut().enumerate() {
                            *x = T::from_f64(m[(r, c)]);
                        }
                    }
                }
            });
        self.check_results(poses.as_slice(), frames, 16, "pose")?;
        self.check_results(jacobians.as_slice(), frames, 6 * nv, "Jacobian")
    }

    /// Forces `(n, nv)` from `(q, v, v̇)` and the external wrenches on the links: the inverse
    /// dynamics `τ = M v̇ + C v + g − Σ Jᵀ W_ext` ([`dynamics::rnea`]). With a free base, the first
    /// six are the wrench the base needs, in the root frame, `(m, f)`.
    pub fn rnea<T: Real>(
        &self,
        q: &Joints<T>,
        v: &Joints<T>,
        a: &Joints<T>,
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
    ) -> Result<Joints<'static, T>> {
        let mut out = self.forces_for(q)?;
        self.rnea_into(q, v, a, gravity, fext, &mut out)?;
        Ok(out)
    }

    /// [`Self::rnea`] into `out`, a caller's `(n, nv)` batch reused from call to call (as
    /// [`Self::fk_into`]); [`Self::crba_into`] and [`Self::aba_into`] likewise.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::batch::{Backend, Joints, TreeRobot};
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Free)?;
    /// let robot = TreeRobot::new(&tree, &Backend::Fast)?;
    /// let (q, zero) = (Joints::new(tree.neutral(), tree.nq())?, Joints::zeros(1, tree.nv()));
    /// let g = Vector3::new(0.0, 0.0, -9.81);
    /// let mut tau = Joints::zeros(1, tree.nv());
    /// robot.rnea_into(&q, &zero, &zero, &g, None, &mut tau)?;
    /// assert_eq!(tau, robot.rnea(&q, &zero, &zero, &g, None)?);
    /// assert!(tau.row(0)[5] > 0.0); // the base holds the arm up: f_z > 0
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn rnea_into<T: Real>(
        &self,
        q: &Joints<T>,
        v: &Joints<T>,
        a: &Joints<T>,
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
        out: &mut Joints<'static, T>,
    ) -> Result<()> {
        self.check_state(q, &[(v, "v"), (a, "a")], gravity, fext)?;
        check_shape("out", &out.shape(), &[q.len(), self.tree.nv()])?;
        self.dynamics(Algorithm::Rnea, q, v, a, gravity, fext, out.as_mut_slice())
    }

    /// Mass matrices `M(q)`, `(n, nv, nv)` ([`dynamics::crba`]).
    pub fn crba<T: Real>(&self, q: &Joints<T>) -> Result<Matrices<T>> {
        let nv = self.tree.nv();
        self.check_size(q, nv * nv)?;
        let mut out = Matrices::<T>::zeros(q.len(), nv)?;
        self.crba_into(q, &mut out)?;
        Ok(out)
    }

    /// [`Self::crba`] into `out`, a caller's `(n, nv, nv)` batch.
    pub fn crba_into<T: Real>(&self, q: &Joints<T>, out: &mut Matrices<T>) -> Result<()> {
        self.check_q(q)?;
        self.tree.check_inertias()?;
        let nv = self.tree.nv();
        check_shape("out", &out.shape(), &[q.len(), nv, nv])?;
        self.dynamics(Algorithm::Crba, q, q, q, &Vector3::zeros(), None, out.as_mut_slice())
    }

    /// Accelerations `(n, nv)` from `(q, v, τ)` and the external wrenches: the forward dynamics
    /// ([`dynamics::aba`]). A configuration whose mass matrix is singular is an error that names
    /// its row.
    pub fn aba<T: Real>(
        &self,
        q: &Joints<T>,
        v: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
    ) -> Result<Joints<'static, T>> {
        let mut out = self.forces_for(q)?;
        self.aba_into(q, v, tau, gravity, fext, &mut out)?;
        Ok(out)
    }

    /// [`Self::aba`] into `out`, a caller's `(n, nv)` batch.
    pub fn aba_into<T: Real>(
        &self,
        q: &Joints<T>,
        v: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
        out: &mut Joints<'static, T>,
    ) -> Result<()> {
        self.check_state(q, &[(v, "v"), (tau, "tau")], gravity, fext)?;
        check_shape("out", &out.shape(), &[q.len(), self.tree.nv()])?;
        self.dynamics(Algorithm::Aba, q, v, tau, gravity, fext, out.as_mut_slice())
    }

    /// A fresh `(n, nv)` batch for `q`'s rows, its size checked first.
    fn forces_for<T: Real>(&self, q: &Joints<T>) -> Result<Joints<'static, T>> {
        self.check_size(q, self.tree.nv())?;
        Ok(Joints::zeroed(q.len(), self.tree.nv()))
    }

    /// `algo` into `out` (`algo.out_len(nv)` per row), the inputs checked: on the fast path in f32
    /// across SIMD lanes, on the GPU in its kernels, else the f64 reference on every core. ABA on
    /// a tree with mimic joints is `M v̇ = τ − h`, `M` and `h` from the backend, solved in f64
    /// ([`dynamics::aba_by_blocks`]). A row whose results are not finite, or whose `M` is
    /// singular, is an error that names it.
    #[allow(clippy::too_many_arguments)]
    fn dynamics<T: Real>(
        &self,
        algo: Algorithm,
        q: &Joints<T>,
        v: &Joints<T>,
        x: &Joints<T>,
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
        out: &mut [T],
    ) -> Result<()> {
        if self.kernel_dynamics(algo, q, v, x, gravity, fext, out)? {
            return Ok(());
        }
        let tree = &self.tree;
        match algo {
            Algorithm::Rnea => self.rows(q, algo, out, |row, q, out| {
                let tau = dynamics::rnea(
                    tree,
                    q,
                    &widen(v.row(row)),
                    &widen(x.row(row)),
                    gravity,
                    &wrenches(fext, row),
                );
                write(tau.as_slice(), out);
                Ok(())
            }),
            Algorithm::Crba => self.rows(q, algo, out, |_, q, out| {
                write(dynamics::crba(tree, q).transpose().as_slice(), out);
                Ok(())
            }),
            Algorithm::Aba => self.rows(q, algo, out, |row, q, out| {
                let a = dynamics::aba(
                    tree,
                    q,
                    &widen(v.row(row)),
                    &widen(x.row(row)),
                    gravity,
                    &wrenches(fext, row),
                )
                .ok_or_else(|| Error::SingularMass { model: tree.name().into(), row })?;
                write(a.as_slice(), out);
                Ok(())
            }),
        }
    }

    /// On the fast path, `algo` in f32 across SIMD lanes; on the GPU, in its kernels: `true`
    /// when one of them wrote `out`; `false` on the reference.
    #[allow(clippy::too_many_arguments)]
    fn kernel_dynamics<T: Real>(
        &self,
        algo: Algorithm,
        q: &Joints<T>,
        v: &Joints<T>,
        x: &Joints<T>,
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
        out: &mut [T],
    ) -> Result<bool> {
        #[cfg(feature = "gpu")]
        let gpu = self.on_gpu();
        #[cfg(not(feature = "gpu"))]
        let gpu: Option<((), ())> = None;
        if self.fast.is_none() && gpu.is_none() {
            return Ok(false);
        }
        let precision =
            if self.in_f32() { crate::layout::Precision::F32 } else { crate::layout::Precision::F64 };
        if self.in_f32() {
            self.check_f32_range(q)?;
        }
        crate::dynamics::check_gravity(precision, gravity)?;
        let nv = self.tree.nv();
        let width = algo.out_len(nv);
        let (v, x) = if algo == Algorithm::Crba { (&[][..], &[][..]) } else { (v.as_slice(), x.as_slice()) };
        let fext = fext.map_or(&[][..], |f| f.as_slice());
        match &self.fast {
            // M v̇ = τ − h: M and h in the lanes, solved in f64 (the GPU's own does likewise).
            Some(fast) if algo == Algorithm::Aba && fast.is_coupled() => {
                let (nq, per) = (self.tree.nq(), 6 * self.tree.frames().len());
                let zero = vec![T::default(); v.len()];
                let branches = crate::dynamics::ltdl::Branches::of(&self.tree);
                let singular = dynamics::aba_by_blocks(&branches, x, out, |rows, m, h| {
                    let q = &q.as_slice()[rows.start * nq..rows.end * nq];
                    let (v, zero) =
                        (&v[rows.start * nv..rows.end * nv], &zero[rows.start * nv..rows.end * nv]);
                    let f = if fext.is_empty() { fext } else { &fext[rows.start * per..rows.end * per] };
                    crate::fast::tree::dynamics_into(fast, Algorithm::Crba, q, &[], &[], &[], gravity, m);
                    crate::fast::tree::dynamics_into(fast, Algorithm::Rnea, q, v, zero, f, gravity, h);
                    Ok::<(), Error>(())
                })?;
                if let Some(row) = singular {
                    return Err(Error::SingularMass { model: self.tree.name().into(), row });
                }
            }
            Some(fast) => {
                // The kernel checks its results in the lanes: no scan of `out` here.
                let bad =
                    crate::fast::tree::dynamics_into(fast, algo, q.as_slice(), v, x, fext, gravity, out);
                return match bad {
                    None => Ok(true),
                    Some(row) if algo == Algorithm::Aba => {
                        Err(Error::SingularMass { model: self.tree.name().into(), row })
                    }
                    Some(row) => Err(overflow(row, algo, "f32: compute in f64")),
                };
            }
            #[cfg(feature = "gpu")]
            None => {
                let (ctx, g) = gpu.expect("on the GPU");
                g.dynamics(ctx, algo, q.as_slice(), v, x, fext, gravity, out)?;
            }
            #[cfg(not(feature = "gpu"))]
            None => unreachable!("the reference returned above"),
        }
        if let Some(k) = first_not_finite(out) {
            if algo == Algorithm::Aba {
                return Err(Error::SingularMass { model: self.tree.name().into(), row: k / width });
            }
            let note = if precision == crate::layout::Precision::F32 { "f32: compute in f64" } else { "f64" };
            return Err(overflow(k / width, algo, note));
        }
        Ok(true)
    }

    /// `algo`'s values for each row of `q` into `out`, each row by `run(row, q in f64, out)`, on
    /// every core. A row whose results are not finite (inputs of magnitudes that overflow f64)
    /// is an error that names it.
    fn rows<T: Real>(
        &self,
        q: &Joints<T>,
        algo: Algorithm,
        out: &mut [T],
        run: impl Fn(usize, &[f64], &mut [T]) -> Result<()> + Sync,
    ) -> Result<()> {
        let width = algo.out_len(self.tree.nv());
        out.par_chunks_exact_mut(width)
            .zip(q.as_slice().par_chunks_exact(self.tree.nq()))
            .enumerate()
            .try_for_each(|(row, (o, q))| run(row, &widen(q), o))?;
        if let Some(k) = first_not_finite(out) {
            let precision =
                if T::PRECISION == crate::layout::Precision::F32 { "f32: compute in f64" } else { "f64" };
            return Err(overflow(k / width, algo, precision));
        }
        Ok(())
    }

    /// Refuses results that are not finite (a configuration, or the model's origins, of
    /// magnitudes that overflow the precision computed in), naming the row and the frame:
    /// `per` values per frame, `frames` per row.
    fn check_results<T: Real>(&self, values: &[T], frames: &[usize], per: usize, what: &str) -> Result<()> {
        let Some(k) = first_not_finite(values) else { return Ok(()) };
        let (row, f) = (k / (per * frames.len()), (k / per) % frames.len());
        let precision = if T::PRECISION == crate::layout::Precision::F32 { "f32" } else { "f64" };
        Err(Error::Shape {
            input: "q".into(),
            message: format!(
                "row {row}: the {what} of frame '{}' is not finite: the configuration's values, or the robot's origins, overflow {precision} here",
                self.tree.frames()[frames[f]].name
            ),
        })
    }

    /// A block's error as the batch's, for the errors of a tree's kernels that
    /// [`Error::in_file`] leaves as they are: those that give their row at the start of their
    /// message (`row 3, joint 'root_joint': its quaternion …`, a target that is not rigid, a
    /// result that is not finite), and a singular mass matrix's. Their row becomes `first +
    /// row`, and their input its file's name where `files` pairs them (as
    /// [`Error::in_file`]'s). Apply it after [`Error::in_file`]: the rest is left as it is.
    ///
    /// ```
    /// use screwbatch::Error;
    /// use screwbatch::batch::TreeRobot;
    /// let e = Error::Shape { input: "targets".into(), message: "row 2, frame 'hand': not rigid".into() };
    /// let e = TreeRobot::rows_from(e, 4096, &[("targets", "goals.npy")]);
    /// assert_eq!(e.to_string(), "goals.npy: row 4098, frame 'hand': not rigid");
    /// let e = TreeRobot::rows_from(Error::SingularMass { model: "m".into(), row: 1 }, 10, &[]);
    /// assert!(matches!(e, Error::SingularMass { row: 11, .. }));
    /// ```
    pub fn rows_from(e: Error, first: usize, files: &[(&str, &str)]) -> Error {
        match e {
            Error::Shape { input, message } => {
                let input = files.iter().find(|(name, _)| *name == input).map_or(input, |f| f.1.into());
                let digits = message
                    .strip_prefix("row ")
                    .map_or(0, |rest| rest.bytes().take_while(u8::is_ascii_digit).count());
                let row = (digits > 0).then(|| message[4..4 + digits].parse::<usize>().ok()).flatten();
                let message = match row {
                    Some(row) => format!("row {}{}", first + row, &message[4 + digits..]),
                    None => message,
                };
                Error::Shape { input, message }
            }
            Error::SingularMass { model, row } => Error::SingularMass { model, row: first + row },
            other => other,
        }
    }

    /// In f32 (the fast path, the GPU in f32), no coordinate beyond what its f32 sine reduces exactly
    /// ([`super::F32_RANGE`]), named by its row and coordinate.
    fn check_f32_range<T: Real>(&self, q: &Joints<T>) -> Result<()> {
        let nq = self.tree.nq();
        match q.as_slice().iter().position(|v| v.to_f64().abs() > super::F32_RANGE) {
            None => Ok(()),
            Some(i) => {
                let (names, _) = self.tree.coordinates();
                let (joint, component) = names[i % nq];
                Err(Error::BeyondF32 {
                    input: "q".into(),
                    row: i / nq,
                    joint: component.map_or(joint.to_string(), |c| format!("{joint}.{c}")),
                    value: q.as_slice()[i].to_f64(),
                    bound: super::F32_RANGE,
                })
            }
        }
    }

    /// q's rows: their width here, their values by the model's check (each coordinate named by
    /// its joint, the quaternions' norms).
    fn check_q<T: Real>(&self, q: &Joints<T>) -> Result<()> {
        if q.dof() != self.tree.nq() {
            let message = format!(
                "{} values per row, but '{}' has {} coordinates",
                q.dof(),
                self.tree.name(),
                self.tree.nq()
            );
            return Err(Error::Shape { input: "q".into(), message });
        }
        self.tree.check_rows(q.as_slice(), "q", false)
    }

    fn check_width<T: Real>(
        &self,
        x: &Joints<T>,
        input: &str,
        width: usize,
        what: &str,
        rows: Option<usize>,
    ) -> Result<()> {
        if x.dof() != width {
            let message =
                format!("{} values per row, but '{}' has {width} {what}", x.dof(), self.tree.name());
            return Err(Error::Shape { input: input.into(), message });
        }
        if let Some(n) = rows.filter(|&n| n != x.len()) {
            return Err(Error::Shape {
                input: input.into(),
                message: format!("{} rows, but q has {n}", x.len()),
            });
        }
        if let Some(k) = x.as_slice().iter().position(|v| !v.to_f64().is_finite()) {
            return Err(Error::Shape {
                input: input.into(),
                message: format!(
                    "row {}, {}: {} is not finite",
                    k / width,
                    match what {
                        "velocities" => self.tree.velocity_name(k % width),
                        _ => self.tree.wrench_name(k % width),
                    },
                    x.as_slice()[k].to_f64()
                ),
            });
        }
        Ok(())
    }

    fn check_frames(&self, frames: &[usize]) -> Result<()> {
        if frames.is_empty() {
            return Err(Error::parameter("frames", "(none)", "name at least one frame, or all"));
        }
        match frames.iter().find(|&&f| f >= self.tree.frames().len()) {
            Some(f) => Err(Error::parameter(
                "frames",
                f,
                format!("'{}' has {} frames", self.tree.name(), self.tree.frames().len()),
            )),
            None => Ok(()),
        }
    }

    pub(super) fn check_state<T: Real>(
        &self,
        q: &Joints<T>,
        others: &[(&Joints<T>, &str)],
        gravity: &Vector3<f64>,
        fext: Option<&Joints<T>>,
    ) -> Result<()> {
        self.check_q(q)?;
        for (x, input) in others {
            self.check_width(x, input, self.tree.nv(), "velocities", Some(q.len()))?;
        }
        if let Some(f) = fext {
            self.check_width(f, "fext", 6 * self.tree.frames().len(), "values (6 per link)", Some(q.len()))?;
        }
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(Error::Shape {
                input: "gravity".into(),
                message: format!("{gravity:?} is not finite"),
            });
        }
        self.tree.check_inertias()
    }

    /// `per_row` scalars for each row of `q` fit in memory ([`super::robot::results_fit`]).
    fn check_size<T: Real>(&self, q: &Joints<T>, per_row: usize) -> Result<()> {
        super::robot::results_fit(q, per_row)
    }
}

/// An output batch whose shape is not the one its inputs ask for, named.
fn check_shape(name: &str, got: &[usize], want: &[usize]) -> Result<()> {
    if got == want {
        return Ok(());
    }
    Err(Error::Shape {
        input: name.into(),
        message: format!("shape {got:?}, where the inputs ask for {want:?}"),
    })
}

/// A row of `algo`'s results that is not finite: its inputs' magnitudes overflow `precision`.
fn overflow(row: usize, algo: Algorithm, precision: &str) -> Error {
    let (what, inputs) = match algo {
        Algorithm::Rnea => ("forces are", "q, v, v̇ and the external wrenches"),
        Algorithm::Crba => ("mass matrix is", "q"),
        Algorithm::Aba => ("accelerations are", "q, v, τ and the external wrenches"),
    };
    Error::Shape {
        input: "q".into(),
        message: format!(
            "row {row}: the {what} not finite: the magnitudes of {inputs} overflow {precision} here"
        ),
    }
}

/// Refuses a tree whose placements f32 cannot hold (beyond 3.4e38), naming the joint or link.
fn check_f32(tree: &Tree) -> Result<()> {
    let beyond = |h: &crate::lie::Pose| {
        h.r.iter().chain(h.p.iter()).copied().find(|x| !crate::layout::Precision::F32.holds(*x))
    };
    let joints = tree.joints().iter().map(|j| (format!("joint '{}''s origin", j.name), &j.placement));
    let links = tree.frames().iter().map(|f| (format!("link '{}''s placement", f.name), &f.placement));
    if let Some((item, value)) =
        joints.chain(links).find_map(|(item, h)| beyond(h).map(|value| (item, value)))
    {
        return Err(Error::ModelBeyondF32 { chain: tree.name().into(), item, value });
    }
    // Each origin within f32, but their sum along a path too (and a slide or a free base's
    // position on it, within F32_RANGE), with room for the moments of the Jacobians' axes about
    // it: a frame's pose and Jacobians stay within f32, and the fast path's results finite.
    const ROOM: f64 = 4.0;
    let mut reach: Vec<f64> = Vec::with_capacity(tree.joints().len());
    for j in tree.joints() {
        let moves = match (j.motion, j.mimic) {
            (crate::model::Motion::Revolute(_), _) => 0.0,
            (_, Some(f)) => super::F32_RANGE * f.multiplier.abs() + f.offset.abs(),
            _ => super::F32_RANGE,
        };
        reach.push(j.parent.map_or(0.0, |p| reach[p]) + j.placement.p.norm() + moves);
    }
    let far = tree.frames().iter().find_map(|f| {
        let r = ROOM * (f.body.map_or(0.0, |b| reach[b]) + f.placement.p.norm());
        (!crate::layout::Precision::F32.holds(r)).then_some((f, r))
    });
    match far {
        None => Ok(()),
        Some((f, value)) => Err(Error::ModelBeyondF32 {
            chain: tree.name().into(),
            item: format!(
                "the distance of link '{}' from the world (its origins above it summed, with their joints' travel), times {ROOM} for the moments in its Jacobians,",
                f.name
            ),
            value,
        }),
    }
}

/// The index of the first value that is not finite, scanned on every core (a tree's results are
/// hundreds of values a row: on one core the scan took a sixth of CRBA's time).
fn first_not_finite<T: Real>(values: &[T]) -> Option<usize> {
    const CHUNK: usize = 1 << 14;
    values.par_chunks(CHUNK).position_first(|c| c.iter().any(|x| !x.to_f64().is_finite())).map(|chunk| {
        chunk * CHUNK + values[chunk * CHUNK..].iter().position(|x| !x.to_f64().is_finite()).unwrap()
    })
}

fn widen<T: Real>(x: &[T]) -> Vec<f64> {
    x.iter().map(|v| v.to_f64()).collect()
}

fn write<T: Real>(values: &[f64], out: &mut [T]) {
    for (o, v) in out.iter_mut().zip(values) {
        *o = T::from_f64(*v);
    }
}

/// A pose's 4x4 matrix, row-major, into `out` (16 values).
fn write_pose<T: Real>(pose: &crate::lie::Pose, out: &mut [T]) {
    write(pose.to_matrix().transpose().as_slice(), out);
}

/// Row `row` of the external wrenches, one per link; none without them.
fn wrenches<T: Real>(fext: Option<&Joints<T>>, row: usize) -> Vec<Wrench> {
    let Some(f) = fext else { return Vec::new() };
    f.row(row)
        .chunks_exact(6)
        .map(|w| Wrench::from_vector(&Vector6::from_iterator(w.iter().map(|x| x.to_f64()))))
        .collect()
}
