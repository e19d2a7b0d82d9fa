//! Every WGSL kernel parses and validates with naga, in both precisions, without an adapter: as
//! written, and as the pipelines build it for a chain (DOF fixed, its loops unrolled).

use screwbatch::gpu::shaders::{ShaderFile, Shape, UNROLL_MAX_DOF, precisions, source, source_for};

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
                let shape = Shape { dof, chain_vec4s: 9 * dof + 4 };
                let text = source_for(file, precision, shape);
                validate(&text, &format!("{} ({}, {dof} joints)", file.name(), precision.name()));
                // The joint loops are gone where the chain is short enough, and kept where not.
                let joint_loops = text.matches("< DOF;").count();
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
