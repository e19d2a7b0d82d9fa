//! The forward kinematics and Jacobian kernels of one block.

use super::*;
use crate::fast::{FastChain, Real};
use crate::kinematics::Frame;

/// How a kernel rounds its pose products: as the shader does, product by product (the workspace
/// and capability studies, whose fast path is the GPU kernel's twin to the bit), or fused into
/// FMAs (forward kinematics and Jacobians for the user, which the reference holds to f32
/// tolerances, not to the shader's bits).
pub(in crate::fast) const SHADER: bool = false;
pub(in crate::fast) const FUSED: bool = true;

/// The factored product of exponentials over the block ([`crate::kinematics::ZFactors`]), with
/// `column(j, h)` called with `h = exp(S_1 θ_1) ··· exp(S_{j−1} θ_{j−1}) G_j`, just before joint
/// j's factor joins it; its products rounded as `R` says ([`SHADER`] or [`FUSED`]).
#[inline(always)]
fn poe<const R: bool>(chain: &FastChain, thetas: &[F], mut column: impl FnMut(usize, &Poses)) -> Poses {
    let mut h = Poses::splat(&chain.links[0]);
    for (j, (pitch, theta)) in chain.pitch.iter().zip(thetas).enumerate() {
        column(j, &h);
        match pitch {
            Some(pitch) => {
                let (s, c) = sincos(*theta);
                if *pitch != 0.0 {
                    h.then_slide::<R>(*theta * *pitch);
                }
                h.then_turn::<R>(s, c);
            }
            None => h.then_slide::<R>(*theta),
        }
        h.then_constant::<R>(&chain.links[j + 1]);
    }
    h
}

#[inline(always)]
fn gather<T: Real>(block: &mut Block, q: &[T], dof: usize, count: usize) {
    for (j, theta) in block.theta.iter_mut().enumerate() {
        for (l, t) in theta.0.iter_mut().enumerate() {
            *t = if l < count { q[l * dof + j].to_f32() } else { 0.0 };
        }
    }
}

/// The first `count` lanes' poses, 12 scalars each (`R` row-major, `p`), `stride` apart.
#[inline(always)]
pub(in crate::fast) fn store_pose<T: Real>(h: &Poses, out: &mut [T], stride: usize, count: usize) {
    for l in 0..count {
        let o = &mut out[l * stride..l * stride + 12];
        for m in 0..9 {
            o[m] = T::from_f32(h.r[m].0[l]);
        }
        for a in 0..3 {
            o[9 + a] = T::from_f32(h.p[a].0[l]);
        }
    }
}

#[inline(always)]
pub(in crate::fast) fn fk_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    out: &mut [T],
) {
    let h = block_pose(chain, block, q, count);
    store_pose(&h, out, 12, count);
}

/// The tip poses of a block.
#[inline(always)]
fn block_pose<T: Real>(chain: &FastChain, block: &mut Block, q: &[T], count: usize) -> Poses {
    gather(block, q, chain.dof, count);
    poe::<FUSED>(
        chain,
        joint_values(chain, &block.theta, &mut block.joints),
        #[inline(always)]
        |_, _| {},
    )
}

/// The tip poses of a block, and its Jacobian columns in `frame`, left in `block.columns`.
#[inline(always)]
fn block_jacobian<const R: bool, T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    frame: Frame,
) -> Poses {
    gather(block, q, chain.dof, count);
    let mut columns = std::mem::take(&mut block.columns);
    let h = space_jacobian::<R>(chain, joint_values(chain, &block.theta, &mut block.joints), &mut columns);
    for col in columns.iter_mut() {
        change_frame(col, &h, frame);
    }
    block.columns = columns;
    h
}

#[inline(always)]
pub(in crate::fast) fn jacobian_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    out: &mut [T],
    frame: Frame,
) {
    let h = block_jacobian::<FUSED, T>(chain, block, q, count, frame);
    let stride = 12 + 6 * chain.dof;
    store_pose(&h, out, stride, count);
    for (j, col) in block.columns.iter().enumerate() {
        for l in 0..count {
            let o = &mut out[l * stride + 12 + 6 * j..l * stride + 18 + 6 * j];
            for e in 0..6 {
                o[e] = T::from_f32(col[e].0[l]);
            }
        }
    }
}

/// The first `count` lanes' poses as row-major 4x4 matrices `[[R, p], [0, 1]]`, 16 scalars each.
#[inline(always)]
fn store_matrix<T: Real>(h: &Poses, out: &mut [T], count: usize) {
    for l in 0..count {
        let o = &mut out[16 * l..16 * (l + 1)];
        for r in 0..3 {
            for c in 0..3 {
                o[4 * r + c] = T::from_f32(h.r[3 * r + c].0[l]);
            }
            o[4 * r + 3] = T::from_f32(h.p[r].0[l]);
        }
        o[12..].copy_from_slice(&[T::default(), T::default(), T::default(), T::from_f32(1.0)]);
    }
}

/// [`fk_block`] in the matrix layout.
#[inline(always)]
pub(in crate::fast) fn fk_matrix_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    out: &mut [T],
) {
    let h = block_pose(chain, block, q, count);
    store_matrix(&h, out, count);
}

/// [`jacobian_block`] in the matrix layouts: poses as 4x4 matrices in `poses`, Jacobians as
/// row-major 6 × dof matrices (rows `(ω, v)`) in `jacobians`.
#[inline(always)]
pub(in crate::fast) fn jacobian_matrix_block<T: Real>(
    chain: &FastChain,
    block: &mut Block,
    q: &[T],
    count: usize,
    poses: &mut [T],
    jacobians: &mut [T],
    frame: Frame,
) {
    let h = block_jacobian::<FUSED, T>(chain, block, q, count, frame);
    store_matrix(&h, poses, count);
    let dof = chain.dof;
    for l in 0..count {
        let o = &mut jacobians[6 * dof * l..6 * dof * (l + 1)];
        for (c, col) in block.columns.iter().enumerate() {
            for r in 0..6 {
                o[r * dof + c] = T::from_f32(col[r].0[l]);
            }
        }
    }
}

/// The tip pose at the joint values `thetas`, and the space Jacobian's columns (2.7), one per
/// coordinate, in `columns`: `Ad_{prefix G_j} Z_j`, from the z axis and origin of
/// `h = prefix G_j`; a coordinate's column gathers `a_j` times those of the joints it drives.
#[inline(always)]
pub(in crate::fast) fn space_jacobian<const R: bool>(
    chain: &FastChain,
    thetas: &[F],
    columns: &mut [[F; 6]],
) -> Poses {
    match &chain.coupling {
        None => poe::<R>(
            chain,
            thetas,
            #[inline(always)]
            |j, h| columns[j] = space_column(chain, j, h),
        ),
        Some(coupling) => {
            columns.fill([F::ZERO; 6]);
            poe::<R>(
                chain,
                thetas,
                #[inline(always)]
                |j, h| {
                    let (c, a) = coupling[j];
                    let col = space_column(chain, j, h);
                    columns[c] = array(|e| columns[c][e] + col[e] * a);
                },
            )
        }
    }
}

/// Joint j's space column from `h = prefix G_j`: `(ẑ, p × ẑ + pitch ẑ)`, or `(0, ẑ)`.
#[inline(always)]
fn space_column(chain: &FastChain, j: usize, h: &Poses) -> [F; 6] {
    let z = h.z();
    match chain.pitch[j] {
        Some(pitch) => {
            let v = cross(&h.p, &z);
            [z[0], z[1], z[2], v[0] + z[0] * pitch, v[1] + z[1] * pitch, v[2] + z[2] * pitch]
        }
        None => [F::ZERO, F::ZERO, F::ZERO, z[0], z[1], z[2]],
    }
}

/// A space column in `frame`, once the tip pose `h` is known.
#[inline(always)]
pub(in crate::fast) fn change_frame(col: &mut [F; 6], h: &Poses, frame: Frame) {
    let w = [col[0], col[1], col[2]];
    let v = [col[3], col[4], col[5]];
    match frame {
        Frame::Space => {}
        Frame::Body => {
            // Ad_{H⁻¹}: ω ← Rᵀ ω, v ← Rᵀ (v − p × ω).
            let pxw = cross(&h.p, &w);
            let wb = h.rotate_back(&w);
            let vb = h.rotate_back(&[v[0] - pxw[0], v[1] - pxw[1], v[2] - pxw[2]]);
            *col = [wb[0], wb[1], wb[2], vb[0], vb[1], vb[2]];
        }
        Frame::WorldAligned => {
            // v ← v + ω × p.
            let wxp = cross(&w, &h.p);
            for a in 0..3 {
                col[3 + a] = v[a] + wxp[a];
            }
        }
    }
}

/// The tip pose and the world-aligned Jacobian of a block, the Jacobian by rows as the
/// workspace measures take it (`rows[a * dof + j]` = entry `a` of column `j`): the fused
/// study's first half, without a trip through memory in the output layout.
#[inline(always)]
pub(in crate::fast) fn world_jacobian_rows(
    chain: &FastChain,
    block: &mut Block,
    q: &[f64],
    count: usize,
    rows: &mut [F],
) -> Poses {
    let h = block_jacobian::<SHADER, f64>(chain, block, q, count, Frame::WorldAligned);
    for (j, col) in block.columns.iter().enumerate() {
        for (a, x) in col.iter().enumerate() {
            rows[a * chain.dof + j] = *x;
        }
    }
    h
}
