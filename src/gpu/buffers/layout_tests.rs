//! The host's uniform structs against the WGSL structs they fill, member by member, as naga lays
//! the WGSL out: a field added, dropped or moved on one side only fails here.

use crate::gpu::shaders::{ShaderFile, Shape, precisions, source, source_for};
use crate::layout::Precision;

/// The struct `name` as naga reads `source`: its members' names and byte offsets, and its
/// size.
pub(crate) fn wgsl_struct_in(source: &str, name: &str) -> (Vec<(String, u32)>, u32) {
    let module =
        naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    let ty = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).expect(name).1;
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            (members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect(), *span)
        }
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

/// The struct `name` of `file` (f32).
pub(crate) fn wgsl_struct(file: ShaderFile, name: &str) -> (Vec<(String, u32)>, u32) {
    wgsl_struct_in(&source(file, Precision::F32), name)
}

/// A `repr(C)` struct's fields and their offsets.
macro_rules! host_members {
    ($t:ty; $($f:ident),* $(,)?) => {
        vec![$((stringify!($f), std::mem::offset_of!($t, $f))),*]
    };
}
pub(crate) use host_members;

/// A baked file (`Shape::baked`, `baked` built from `host` in `precision`) holds the host's
/// scalars in the host's order, snapped and in `precision`, reads none of them from the
/// uniform (`uniform_reads`, the text that reads it), and validates.
pub(crate) fn assert_baked(
    file: ShaderFile,
    precision: Precision,
    dof: u32,
    host: &[f64],
    baked: &str,
    uniform_reads: &str,
) {
    let literals: Vec<f64> = baked
        .split(['(', ')', ','])
        .filter_map(|t| match precision {
            // An f32 literal names the f32 nearest it, as WGSL converts it.
            Precision::F32 => t.trim().parse::<f32>().ok().map(f64::from),
            Precision::F64 => t.trim().parse::<f64>().ok(),
        })
        .collect();
    let expected: Vec<f64> = host
        .iter()
        .map(|&x| match precision {
            Precision::F32 => f64::from(crate::kinematics::fk::snapped(x) as f32),
            Precision::F64 => crate::kinematics::fk::snapped(x),
        })
        .collect();
    assert_eq!(literals, expected, "{} ({})", file.name(), precision.name());
    let shape = Shape { dof, baked: Some(baked.into()), ..Shape::default() };
    let text = source_for(file, precision, &shape, precision == Precision::F32, false);
    assert!(!text.contains(uniform_reads), "{} reads the uniform", file.name());
    let module =
        naga::front::wgsl::parse_str(&text).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
}

/// The WGSL struct `name` of `file`, built for `shape` in each precision the file is built
/// in, has the host's members at the host's f64 offsets in f64, and at half of them in f32;
/// its size is the host's `size` rounded up to whole vec4s.
pub(crate) fn assert_matches(
    file: ShaderFile,
    shape: &Shape,
    name: &str,
    host: &[(&str, usize)],
    size: usize,
) {
    for &precision in precisions(file) {
        let scale = 8 / precision.size();
        let (members, span) = wgsl_struct_in(&source_for(file, precision, shape, false, false), name);
        let host: Vec<(String, u32)> =
            host.iter().map(|&(n, o)| (n.to_string(), (o / scale) as u32)).collect();
        assert_eq!(members, host, "{name} in {}", precision.name());
        let vec4 = 32 / scale;
        assert_eq!(
            span as usize,
            (size / scale).next_multiple_of(vec4),
            "{name}'s size in {}",
            precision.name()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::assert_matches;
    use crate::gpu::shaders::{ShaderFile, Shape};

    /// A layout mismatch the test must catch: a pose member one scalar off.
    #[test]
    #[should_panic(expected = "PackedPose")]
    fn a_mismatch_fails() {
        let shape = Shape { dof: 7, ..Shape::default() };
        assert_matches(ShaderFile::Fk, &shape, "PackedPose", &[("rows", 8)], 96);
    }
}
