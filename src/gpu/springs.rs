//! A spatial spring's energy and wrench on the GPU (`shaders/springs.wgsl`): one invocation per
//! relative pose, the spring's constants uploaded once per call.

use bytemuck::{Pod, Zeroable};

use super::Precision;
use super::buffers::{Constants, HostStruct, Launch};
use super::context::GpuContext;
use super::shaders::ShaderFile;
use crate::error::Result;
use crate::layout::Real;
use crate::lie::Spring;

/// `SpringConstants` of shaders/springs.wgsl: `G_o`, `G_c` and `K_t` by rows, each row a vec4
/// whose last entry is unused, then `½ tr K_o` in a vec4.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct SpringConstants {
    pub g_o: [[f64; 4]; 3],
    pub g_c: [[f64; 4]; 3],
    pub k_t: [[f64; 4]; 3],
    pub half_trace_k_o: [f64; 4],
}
const _: () = assert!(std::mem::size_of::<SpringConstants>() == 40 * 8);

impl SpringConstants {
    fn new(s: &Spring) -> Self {
        let rows = |m: &nalgebra::Matrix3<f64>| [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)], 0.0]);
        SpringConstants {
            g_o: rows(&Spring::co_stiffness(&s.k_o)),
            g_c: rows(&Spring::co_stiffness(&s.k_c)),
            k_t: rows(&s.k_t),
            half_trace_k_o: [0.5 * s.k_o.trace(), 0.0, 0.0, 0.0],
        }
    }
}

/// Per pose of `poses` (row-major 4x4s, unchecked), the spring's energy then its wrench `(m, f)`
/// on body i: 7 values per pose, in `precision`.
pub fn evaluate<T: Real>(
    ctx: &GpuContext,
    precision: Precision,
    spring: &Spring,
    poses: &[T],
) -> Result<Vec<T>> {
    ctx.require(precision)?;
    let mut host = HostStruct::default();
    host.push("constants", &[SpringConstants::new(spring)]);
    let constants = Constants::new(ctx, "spring", &host, precision)?;
    ctx.run(&Launch {
        file: ShaderFile::Springs,
        entry: "spring_kernel",
        precision,
        constants: Some(&constants),
        dof: 0,
        iterations: 0,
        seed: 0,
        input: poses.into(),
        in_stride: 16,
        out_stride: 7,
        vec4_rows: false,
        group: 0,
        per_row: 1,
    })
}

#[cfg(test)]
mod tests {
    use super::super::buffers::layout_tests::{assert_matches, host_members};
    use super::super::shaders::{ShaderFile, Shape};
    use super::SpringConstants;

    #[test]
    fn spring_constants_match_springs_wgsl() {
        let host = host_members!(SpringConstants; g_o, g_c, k_t, half_trace_k_o);
        let size = std::mem::size_of::<SpringConstants>();
        assert_matches(ShaderFile::Springs, &Shape::default(), "SpringConstants", &host, size);
    }
}
