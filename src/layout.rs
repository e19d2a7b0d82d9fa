//! What every backend shares below the batched API: the scalar types a kernel computes in
//! ([`Precision`], [`Real`]) and the one scan of a batch's values ([`any_value`]). Inside the
//! crate, the kernels' own flat rows: a pose as 12 scalars (`R` row-major, then `p`), a twist as
//! 6 (`(ω, v)`). Callers see poses only as the batched API's typed batches, row-major 4x4 matrices.

use crate::lie::Pose;
#[cfg(feature = "gpu")]
use crate::lie::Twist;

/// A pose as 12 scalars: `R` row-major, then `p`.
pub(crate) fn pose_to_flat(h: &Pose) -> [f64; 12] {
    let r = &h.r;
    [
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
        h.p.x,
        h.p.y,
        h.p.z,
    ]
}

/// The pose of 12 scalars.
pub(crate) fn pose_from_flat(x: &[f64]) -> Pose {
    Pose::new(nalgebra::Matrix3::from_row_slice(&x[..9]), nalgebra::Vector3::new(x[9], x[10], x[11]))
}

/// The twist of 6 scalars.
#[cfg(feature = "gpu")]
pub(crate) fn twist_from_flat(x: &[f64]) -> Twist {
    Twist::new(nalgebra::Vector3::new(x[0], x[1], x[2]), nalgebra::Vector3::new(x[3], x[4], x[5]))
}

/// The scalar type a kernel computes in: f64 for the reference, f32 for the fast path, either
/// on the GPU (f64 where the adapter has `SHADER_F64`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    pub const ALL: [Precision; 2] = [Precision::F32, Precision::F64];

    /// Bytes per scalar.
    pub fn size(self) -> usize {
        match self {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }
    /// As the command line, Python and the summaries spell it.
    ///
    /// ```
    /// use screwbatch::layout::Precision;
    /// assert_eq!(Precision::ALL.map(Precision::name), ["f32", "f64"]);
    /// assert_eq!("f64".parse::<Precision>()?, Precision::F64);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }

    /// The largest magnitude the scalar type holds: about 3.4e38 for f32.
    pub fn largest(self) -> f64 {
        match self {
            Precision::F32 => f32::MAX as f64,
            Precision::F64 => f64::MAX,
        }
    }

    /// [`Precision::largest`] as messages write it: `3.4028235e38` for f32.
    pub fn largest_text(self) -> &'static str {
        match self {
            Precision::F32 => "3.4028235e38",
            Precision::F64 => "1.7976931348623157e308",
        }
    }

    /// Whether `x` is finite in this type: a finite f64 beyond [`Precision::largest`] is
    /// infinite once rounded to f32.
    ///
    /// ```
    /// use screwbatch::layout::Precision;
    /// assert!(Precision::F32.holds(3e38) && !Precision::F32.holds(1e300));
    /// assert!(Precision::F64.holds(1e300) && !Precision::F64.holds(f64::NAN));
    /// ```
    pub fn holds(self, x: f64) -> bool {
        x.abs() <= self.largest()
    }
}

crate::names::named!(Precision, "precisions", "precision");

/// What copying a scalar type to and from the GPU needs of it: plain old data
/// (`bytemuck::Pod`) with the `gpu` feature, and `Copy` alone without it (the mathematics alone
/// does not depend on bytemuck).
#[cfg(feature = "gpu")]
pub trait PlainData: bytemuck::Pod {}
#[cfg(feature = "gpu")]
impl<T: bytemuck::Pod> PlainData for T {}
#[cfg(not(feature = "gpu"))]
pub trait PlainData: Copy {}
#[cfg(not(feature = "gpu"))]
impl<T: Copy> PlainData for T {}

/// Whether `bad` holds for any value of `x`: Or-ed over blocks of 64, which vectorises (no
/// early exit within a block), the blocks of 65,536 on every core. The batch checks' one scan.
///
/// ```
/// use screwbatch::layout::any_value;
/// assert!(any_value(&[1.0, f64::NAN, 3.0], |v| !v.is_finite()));
/// assert!(!any_value(&[1.0f32, 2.0], |v| v.abs() > 10.0));
/// ```
pub fn any_value<T: Real>(x: &[T], bad: impl Fn(f64) -> bool + Sync) -> bool {
    use rayon::prelude::*;
    x.par_chunks(1 << 16)
        .any(|part| part.chunks(64).any(|c| c.iter().fold(false, |out, v| out | bad(v.to_f64()))))
}

/// The scalars of a batch in memory: f64, or f32 for half the memory traffic (a resident batch
/// like the GPU's, a float32 NumPy array). The fast path computes in f32 either way.
pub trait Real: PlainData + Default + PartialEq + std::fmt::Debug + Send + Sync + 'static {
    fn to_f32(self) -> f32;
    fn from_f32(x: f32) -> Self;
    fn to_f64(self) -> f64;
    fn from_f64(x: f64) -> Self;
    /// The precision a kernel that computes in this type has.
    const PRECISION: Precision;
    /// `x` in f64: borrowed as it is where it is f64 already, else copied once. How a kernel
    /// that computes in f64 (the reference, a coupled chain's reduction) reads either batch.
    ///
    /// ```
    /// use std::borrow::Cow;
    /// use screwbatch::layout::Real;
    /// assert!(matches!(f64::widened(&[1.0, 2.0]), Cow::Borrowed(_)));
    /// assert_eq!(f32::widened(&[0.5, 0.25]).as_ref(), &[0.5, 0.25]);
    /// ```
    fn widened(x: &[Self]) -> std::borrow::Cow<'_, [f64]>;
    /// `n` zeros for a batch's results, allocated zeroed (for floats, the allocator's zero
    /// pages: whoever writes them first touches them, such as a kernel on every core), and
    /// advised on Linux as transparent huge pages over every whole 2 MiB (`madvise(2)`,
    /// `MADV_HUGEPAGE`; numpy does the same for its large arrays). A fresh batch's first write
    /// faults its pages in: at 4 KiB a page that fault was most of the fast path's allocating
    /// time from 1e5 configurations up on a 2-core VM, and at 2 MiB it is 512 times rarer
    /// (BENCHMARKS.md: the log's entry on fresh batches in transparent huge pages). The advice
    /// changes no value; where the kernel refuses it nothing changes at all.
    ///
    /// ```
    /// use screwbatch::layout::Real;
    /// let poses = f32::zeros(12 * 1_000_000); // a million poses' worth, in 2 MiB pages
    /// assert!(poses.len() == 12_000_000 && poses.iter().all(|&x| x == 0.0));
    /// ```
    fn zeros(n: usize) -> Vec<Self> {
        let v = vec![Self::default(); n];
        #[cfg(target_os = "linux")]
        advise_huge_pages(&v);
        v
    }
}

impl Real for f64 {
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline(always)]
    fn from_f32(x: f32) -> Self {
        f64::from(x)
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    fn widened(x: &[Self]) -> std::borrow::Cow<'_, [f64]> {
        std::borrow::Cow::Borrowed(x)
    }
    const PRECISION: Precision = Precision::F64;
}

impl Real for f32 {
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline(always)]
    fn from_f32(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    fn widened(x: &[Self]) -> std::borrow::Cow<'_, [f64]> {
        std::borrow::Cow::Owned(x.iter().map(|&v| f64::from(v)).collect())
    }
    const PRECISION: Precision = Precision::F32;
}

/// `madvise(MADV_HUGEPAGE)` over the 2 MiB-aligned extents inside `v`: the only ones a huge page
/// can back, and page-aligned for every page size up to 2 MiB.
#[cfg(target_os = "linux")]
fn advise_huge_pages<T>(v: &[T]) {
    const HUGE: usize = 2 << 20;
    let (first, past) = (v.as_ptr() as usize, v.as_ptr() as usize + std::mem::size_of_val(v));
    let (start, end) = (first.next_multiple_of(HUGE), past / HUGE * HUGE);
    if end > start {
        // SAFETY: [start, end) lies inside `v`'s allocation, which is ours; MADV_HUGEPAGE only
        // changes how the kernel backs those pages, never their contents. Its result is advice's
        // too: an error (a kernel without transparent huge pages) leaves the pages as they were.
        unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(test)]
mod tests {
    use super::{Real, pose_from_flat, pose_to_flat};
    use crate::lie::Pose;

    /// The flat pose is `R` row-major, then `p`, and reads back to the same pose.
    #[test]
    fn a_flat_pose_is_r_row_major_then_p() {
        let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let flat = pose_to_flat(&h);
        assert!((flat[1] + 1.0).abs() < 1e-15 && flat[9] == 0.1); // R[0][1] = −sin(π/2), then p
        assert_eq!(pose_from_flat(&flat), h);
    }

    #[test]
    fn zeros_are_zeros_of_the_length_asked() {
        for len in [0, 1, 1000, (2 << 20) / 8 + 3, 3 << 20] {
            let v = f64::zeros(len);
            assert_eq!(v.len(), len);
            assert!(v.iter().all(|&x| x.to_bits() == 0), "{len}: not +0.0 everywhere");
        }
    }

    /// The advice took: the mapping that holds a 64 MiB batch's first whole 2 MiB carries
    /// `hg` (huge-page advised) in /proc/self/smaps. Skipped on a kernel without transparent
    /// huge pages, where madvise refuses it.
    #[cfg(target_os = "linux")]
    #[test]
    fn zeros_advise_huge_pages_on_linux() {
        if !std::path::Path::new("/sys/kernel/mm/transparent_hugepage").exists() {
            eprintln!("skipped: this kernel has no transparent huge pages");
            return;
        }
        let v = f32::zeros(16 << 20);
        let at = (v.as_ptr() as usize).next_multiple_of(2 << 20);
        let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
        let mut inside = false;
        for line in smaps.lines() {
            let range = line.split_whitespace().next().and_then(|r| r.split_once('-'));
            if let Some((lo, hi)) = range.and_then(|(a, b)| {
                Some((usize::from_str_radix(a, 16).ok()?, usize::from_str_radix(b, 16).ok()?))
            }) {
                inside = (lo..hi).contains(&at);
            } else if inside && line.starts_with("VmFlags:") {
                assert!(line.split_whitespace().any(|f| f == "hg"), "no huge-page advice: {line}");
                return;
            }
        }
        panic!("no mapping in /proc/self/smaps holds {at:#x}");
    }
}
