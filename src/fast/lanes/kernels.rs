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

/// The 4x4 transpose of `_MM_TRANSPOSE4_PS`: row i of the result is column i of `a, b, c, d`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn transpose4(
    a: std::arch::x86_64::__m128,
    b: std::arch::x86_64::__m128,
    c: std::arch::x86_64::__m128,
    d: std::arch::x86_64::__m128,
) -> [[f32; 4]; 4] {
    use std::arch::x86_64::*;
    // SAFETY: SSE is in the x86-64 baseline; __m128 and [f32; 4] are the same 16 bytes.
    unsafe {
        let (t0, t1) = (_mm_unpacklo_ps(a, b), _mm_unpackhi_ps(a, b));
        let (t2, t3) = (_mm_unpacklo_ps(c, d), _mm_unpackhi_ps(c, d));
        std::mem::transmute([
            _mm_movelh_ps(t0, t2),
            _mm_movehl_ps(t2, t0),
            _mm_movelh_ps(t1, t3),
            _mm_movehl_ps(t3, t1),
        ])
    }
}

/// Reads every lane's `rows.len()` consecutive scalars into `rows`, the inverse of
/// [`store_rows`]: `rows[m][l] = q[l · stride + m]` for all [`LANES`] lanes, by 4x4 transposes
/// on x86-64, four scalars and four lanes at a time.
#[inline(always)]
pub(in crate::fast) fn load_rows<T: Real>(q: &[T], stride: usize, rows: &mut [F]) {
    let n = rows.len();
    let q = &q[..(LANES - 1) * stride + n];
    #[allow(unused_mut)]
    let mut m = 0;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        while m + 4 <= n {
            for k in 0..LANES / 4 {
                let load = |i: usize| {
                    let l = 4 * k + i;
                    let x: &[T; 4] = (&q[l * stride + m..l * stride + m + 4]).try_into().unwrap();
                    // SAFETY: SSE is in the x86-64 baseline. (Built in registers: four f32 written
                    // to memory and loaded as one would stall the load on f64 input.)
                    unsafe { _mm_set_ps(x[3].to_f32(), x[2].to_f32(), x[1].to_f32(), x[0].to_f32()) }
                };
                let u = transpose4(load(0), load(1), load(2), load(3));
                for (i, u) in u.into_iter().enumerate() {
                    rows[m + i].0[4 * k..4 * k + 4].copy_from_slice(&u);
                }
            }
            m += 4;
        }
    }
    for (r, row) in rows.iter_mut().enumerate().skip(m) {
        for l in 0..LANES {
            row.0[l] = q[l * stride + r].to_f32();
        }
    }
}

/// The first `count` lanes' rows as [`load_rows`] reads them, and zeros in the lanes past
/// `count` (a valid input to every kernel: their outputs are not written) and in every lane
/// where `q` is empty (an argument that a kernel takes as zero, such as RNEA's absent `q̈`).
#[inline(always)]
pub(in crate::fast) fn gather_rows<T: Real>(q: &[T], stride: usize, count: usize, rows: &mut [F]) {
    if q.is_empty() {
        rows.iter_mut().for_each(|row| *row = F::ZERO);
    } else if count == LANES {
        load_rows(q, stride, rows);
    } else {
        for (m, row) in rows.iter_mut().enumerate() {
            for (l, v) in row.0.iter_mut().enumerate() {
                *v = if l < count { q[l * stride + m].to_f32() } else { 0.0 };
            }
        }
    }
}

/// Writes `n` rows (`row(m)`, one scalar per lane each) as every lane's consecutive scalars:
/// `out[l · stride + m] = row(m)[l]` for all [`LANES`] lanes. On x86-64 by 4x4 transposes in
/// SSE registers (`_MM_TRANSPOSE4_PS`), four rows and four lanes at a time, then the rest one by
/// one: LLVM compiled the plain loop into gathers or scalar moves, a fifth of FK's time.
#[inline(always)]
pub(in crate::fast) fn store_rows<'a, T: Real>(
    n: usize,
    row: impl Fn(usize) -> &'a F,
    out: &mut [T],
    stride: usize,
) {
    let out = &mut out[..(LANES - 1) * stride + n];
    #[allow(unused_mut)]
    let mut m = 0;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        while m + 4 <= n {
            for k in 0..LANES / 4 {
                // SAFETY: each row holds LANES f32, and 4k + 3 < LANES. (Not `[0, 1, 2, 3].map`,
                // which LLVM left out of line.)
                let load = |i: usize| unsafe { _mm_loadu_ps(row(m + i).0.as_ptr().add(4 * k)) };
                let (a, b, c, d) = (load(0), load(1), load(2), load(3));
                // u[i] holds lane 4k + i's four scalars.
                let u = transpose4(a, b, c, d);
                for (i, u) in u.into_iter().enumerate() {
                    let l = 4 * k + i;
                    let o: &mut [T; 4] = (&mut out[l * stride + m..l * stride + m + 4]).try_into().unwrap();
                    for e in 0..4 {
                        o[e] = T::from_f32(u[e]);
                    }
                }
            }
            m += 4;
        }
    }
    for r in m..n {
        let row = row(r);
        for l in 0..LANES {
            out[l * stride + r] = T::from_f32(row.0[l]);
        }
    }
}

/// `out` from the start of `staging`, in order: a block's rows written by [`store_rows`] into
/// the staging rows (in L1), then out in whole cache lines; with `stream`, by non-temporal
/// stores on x86-64 (see [`Block::stream`]).
#[inline(always)]
fn copy_out<T: Real>(staging: &[f32], out: &mut [T], stream: bool) {
    #[cfg(target_arch = "x86_64")]
    if stream {
        return stream_out(staging, out);
    }
    let _ = stream;
    for (o, s) in out.iter_mut().zip(staging) {
        *o = T::from_f32(*s);
    }
}

/// [`copy_out`] by `movntps` / `movntpd` (SSE, SSE2: the x86-64 baseline), 16 aligned bytes at
/// a time, the unaligned ends by plain stores. The caller fences (`sfence`) before the output
/// is read by another thread.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn stream_out<T: Real>(staging: &[f32], out: &mut [T]) {
    use std::arch::x86_64::*;
    let n = out.len().min(staging.len());
    let size = std::mem::size_of::<T>();
    let step = 16 / size;
    let head = ((16 - out.as_ptr() as usize % 16) % 16 / size).min(n);
    let body = head + (n - head) / step * step;
    let plain = |out: &mut [T], range: std::ops::Range<usize>| {
        for i in range {
            out[i] = T::from_f32(staging[i]);
        }
    };
    plain(out, 0..head);
    let f32s = T::PRECISION == crate::layout::Precision::F32;
    let mut i = head;
    while i < body {
        // SAFETY: out[i..i + step] is in bounds and 16-byte aligned (head aligned it, and each
        // step is 16 bytes); staging holds at least n ≥ i + step f32. T is f32 or f64 (the two
        // precisions), chosen by PRECISION.
        unsafe {
            let o = out.as_mut_ptr().add(i);
            let x = staging.as_ptr().add(i);
            if f32s {
                _mm_stream_ps(o as *mut f32, _mm_loadu_ps(x));
            } else {
                let pair = _mm_castsi128_ps(_mm_loadl_epi64(x as *const __m128i));
                _mm_stream_pd(o as *mut f64, _mm_cvtps_pd(pair));
            }
        }
        i += step;
    }
    plain(out, body..n);
}

/// The first `count` lanes' poses, 12 scalars each (`R` row-major, `p`), `stride` apart.
#[inline(always)]
pub(in crate::fast) fn store_pose<T: Real>(h: &Poses, out: &mut [T], stride: usize, count: usize) {
    if count == LANES {
        store_rows(
            12,
            #[inline(always)]
            |m| if m < 9 { &h.r[m] } else { &h.p[m - 9] },
            out,
            stride,
        );
        return;
    }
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
    gather_rows(q, chain.dof, count, &mut block.theta);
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
    gather_rows(q, chain.dof, count, &mut block.theta);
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
    if count == LANES {
        // Written into the staging rows, then copied out in order: the transposes' 16-byte
        // stores straight into the output, four lanes' rows at a time, ran the Jacobian at 1e6
        // (216 MB) at 0.8x of the plain loop's, in order 1.0x.
        let staging = &mut block.staging;
        store_pose(&h, staging, stride, count);
        let columns = block.columns.as_flattened();
        store_rows(
            6 * chain.dof,
            #[inline(always)]
            |m| &columns[m],
            &mut staging[12..],
            stride,
        );
        copy_out(staging, &mut out[..LANES * stride], block.stream);
        return;
    }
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
fn store_matrix<T: Real>(h: &Poses, out: &mut [T], count: usize, staging: &mut [f32], stream: bool) {
    if count == LANES {
        const ONE: F = F::splat(1.0);
        store_rows(
            16,
            #[inline(always)]
            |m| match (m / 4, m % 4) {
                (3, 3) => &ONE,
                (3, _) => &F::ZERO,
                (r, 3) => &h.p[r],
                (r, c) => &h.r[3 * r + c],
            },
            staging,
            16,
        );
        copy_out(staging, &mut out[..LANES * 16], stream);
        return;
    }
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
    store_matrix(&h, out, count, &mut block.staging, block.stream);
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
    store_matrix(&h, poses, count, &mut block.staging, block.stream);
    let dof = chain.dof;
    if count == LANES {
        // The columns copied into the matrix's row order first, which spares `store_rows` a
        // division by dof per row; then through the staging rows, as in `jacobian_block`.
        for (r, row) in block.rows.chunks_exact_mut(dof).enumerate() {
            for (x, col) in row.iter_mut().zip(&block.columns) {
                *x = col[r];
            }
        }
        let rows = &block.rows;
        store_rows(
            6 * dof,
            #[inline(always)]
            |m| &rows[m],
            &mut block.staging,
            6 * dof,
        );
        copy_out(&block.staging, &mut jacobians[..LANES * 6 * dof], block.stream);
        return;
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Lane l's scalar m, distinct for every (l, m).
    fn value(l: usize, m: usize) -> f32 {
        (100 * l + m) as f32 + 0.5
    }

    /// The streaming copy writes what the plain one does, at every alignment of the output's
    /// start and for lengths around its 16-byte steps, in f32 and f64, and nothing beyond.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn streamed_copy_is_the_plain_copy() {
        let staging: Vec<f32> = (0..300).map(|i| i as f32 * 0.75 - 7.0).collect();
        for len in [0, 1, 2, 3, 4, 5, 7, 8, 9, 31, 256, 299] {
            for skip in 0..4 {
                let mut a = vec![f32::NAN; len + skip + 2];
                let mut b = vec![f64::NAN; len + skip + 2];
                copy_out(&staging, &mut a[skip..skip + len], true);
                copy_out(&staging, &mut b[skip..skip + len], true);
                unsafe { std::arch::x86_64::_mm_sfence() };
                for i in 0..a.len() {
                    let want = if (skip..skip + len).contains(&i) { Some(staging[i - skip]) } else { None };
                    match want {
                        Some(x) => assert!(a[i] == x && b[i] == f64::from(x), "len {len} skip {skip} at {i}"),
                        None => assert!(a[i].is_nan() && b[i].is_nan(), "len {len} skip {skip}: {i} written"),
                    }
                }
            }
        }
    }

    /// `store_rows` and `load_rows` against the plain loops, for every row count around the
    /// transposes' four (and none), strides from tight to loose, into f32 and f64, with the
    /// scalars between the lanes' runs left untouched (poisoned first).
    #[test]
    fn store_and_load_rows_transpose_every_lane() {
        for n in (0..=13).chain([16, 42]) {
            for stride in [n, n + 1, n + 5] {
                let rows: Vec<F> = (0..n).map(|m| F(array(|l| value(l, m)))).collect();
                let len = (LANES - 1) * stride + n;
                let mut out32 = vec![f32::NAN; len + 3];
                let mut out64 = vec![f64::NAN; len];
                store_rows(n, |m| &rows[m], &mut out32, stride);
                store_rows(n, |m| &rows[m], &mut out64, stride);
                for (i, (&x, &y)) in out32.iter().zip(&out64).enumerate() {
                    let (l, m) = (i / stride.max(1), i % stride.max(1));
                    if m < n && l < LANES {
                        assert_eq!(x, value(l, m), "n {n} stride {stride} lane {l} scalar {m}");
                        assert_eq!(y, f64::from(value(l, m)));
                    } else {
                        assert!(x.is_nan() && y.is_nan(), "n {n} stride {stride}: {i} written");
                    }
                }
                assert!(out32[len..].iter().all(|x| x.is_nan()));

                let (mut back, mut back32) = (vec![F::splat(f32::NAN); n], vec![F::splat(f32::NAN); n]);
                load_rows(&out64, stride, &mut back);
                load_rows(&out32, stride, &mut back32);
                for (m, (row, row32)) in back.iter().zip(&back32).enumerate() {
                    assert_eq!(row.0, rows[m].0, "n {n} stride {stride} row {m}");
                    assert_eq!(row32.0, rows[m].0, "f32, n {n} stride {stride} row {m}");
                }
            }
        }
    }
}
