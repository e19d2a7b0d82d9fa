//! Every WGSL kernel parses and validates with naga, in both precisions, without an adapter: as
//! written, and as the pipelines build it for a chain (DOF fixed, its loops unrolled), with and
//! without the u64-paired loads and stores.

use screwbatch::gpu::Precision;
use screwbatch::gpu::shaders::{
    CouplingMap, MAX_COUPLED_JOINTS, ShaderFile, Shape, UNROLL_MAX_DOF, precisions, source, source_for,
};

fn validate(text: &str, what: &str) {
    let module =
        naga::front::wgsl::parse_str(text).unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(text)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(text)));
}

#[test]
fn every_shader_validates_in_both_precisions() {
    for file in ShaderFile::ALL {
        for &precision in precisions(file) {
            validate(&source(file, precision), &format!("{} ({})", file.name(), precision.name()));
        }
    }
}

#[test]
fn every_shader_validates_as_built_for_a_chain() {
    for file in ShaderFile::ALL {
        for &precision in precisions(file) {
            for dof in [1, 6, 7, UNROLL_MAX_DOF, UNROLL_MAX_DOF + 1] {
                let shape = Shape { dof, ..Shape::default() };
                let paired = source_for(file, precision, &shape, true);
                validate(
                    &paired,
                    &format!("{} ({}, {dof} joints, u64 pairs)", file.name(), precision.name()),
                );
                let text = source_for(file, precision, &shape, false);
                validate(&text, &format!("{} ({}, {dof} joints)", file.name(), precision.name()));
                // The joint loops are gone where the chain is short enough, and kept where not.
                let joint_loops = text.matches("< DOF;").count() + text.matches("< JOINTS;").count();
                if dof <= UNROLL_MAX_DOF {
                    assert_eq!(
                        joint_loops,
                        0,
                        "{} ({dof} joints): a joint loop was not unrolled",
                        file.name()
                    );
                } else if matches!(file, ShaderFile::Fk | ShaderFile::Dynamics) {
                    assert!(joint_loops > 0, "{} ({dof} joints) unrolled past its limit", file.name());
                }
            }
        }
    }
}

/// A chain with mimic joints coupled: more joints than coordinates, the map built in, every
/// kernel still valid, and the joint loops unrolled.
#[test]
fn every_shader_validates_as_built_for_a_coupled_chain() {
    let mut coordinate_of = [0u8; MAX_COUPLED_JOINTS];
    coordinate_of[..10].copy_from_slice(&[0, 1, 2, 3, 4, 5, 6, 7, 8, 8]);
    let shape = Shape { dof: 9, coupling: Some(CouplingMap { joints: 10, coordinate_of }), baked: None };
    for file in ShaderFile::ALL {
        for &precision in precisions(file) {
            let text = source_for(file, precision, &shape, false);
            validate(&text, &format!("{} ({}, coupled)", file.name(), precision.name()));
            if file == ShaderFile::Jacobian {
                assert!(
                    text.contains("const COUPLED: bool = true;") && text.contains("8u, 8u"),
                    "the map is built in"
                );
                assert_eq!(text.matches("< JOINTS;").count() + text.matches("< DOF;").count(), 0);
            }
        }
    }
}

/// The u64 pairs replace the one line that writes a vec4 and the one that reads one, in f32 only,
/// and every vec4 row of the output and the input goes through them: an entry point that wrote
/// `output4` directly beside `output_pairs` would bind one binding twice, which naga refuses (and
/// the experiment that found it did).
#[test]
fn u64_pairs_replace_the_vec4_load_and_store_in_f32_only() {
    let shape = Shape { dof: 7, ..Shape::default() };
    for file in [ShaderFile::Fk, ShaderFile::Jacobian] {
        let f32 = source_for(file, Precision::F32, &shape, true);
        assert!(f32.contains("output_pairs[k] = vec2<u64>"), "{}: f32 stores are paired", file.name());
        let f64 = source_for(file, Precision::F64, &shape, true);
        assert_eq!(f64, source_for(file, Precision::F64, &shape, false), "{}: f64 is unchanged", file.name());
        assert!(f32.contains("let b = input_pairs[k];"), "{}: f32 loads are paired", file.name());
        assert_eq!(f32.matches("output4[").count(), 0, "{}: a vec4 written past store4", file.name());
        assert_eq!(f32.matches("input4[").count(), 0, "{}: a vec4 read past load4", file.name());
    }
}
