//! Every WGSL kernel parses and validates with naga, in both precisions, without an adapter: as
//! written, and as the pipelines build it for a chain (DOF fixed, its loops unrolled), with and
//! without the u64-paired loads and stores, and with and without the input read as texels.

use screwbatch::gpu::Precision;
use screwbatch::gpu::shaders::{
    CouplingMap, MAX_COUPLED_JOINTS, ShaderFile, Shape, UNROLL_MAX_DOF, WORKGROUP, input_texel_scalars,
    precisions, source, source_for,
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
                for (paired, texels) in [(true, false), (true, true), (false, true)] {
                    validate(
                        &source_for(file, precision, &shape, paired, texels),
                        &format!(
                            "{} ({}, {dof} joints, u64 pairs {paired}, texels {texels})",
                            file.name(),
                            precision.name()
                        ),
                    );
                }
                let text = source_for(file, precision, &shape, false, false);
                validate(&text, &format!("{} ({}, {dof} joints)", file.name(), precision.name()));
                // The joint loops are gone where the chain is short enough, and kept where not.
                let joint_loops = ["< DOF;", "< JOINTS;", "< DOF_PAIRS;"]
                    .iter()
                    .map(|l| text.matches(l).count())
                    .sum::<usize>();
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
    let shape =
        Shape { dof: 9, coupling: Some(CouplingMap { joints: 10, coordinate_of }), ..Shape::default() };
    for file in ShaderFile::ALL {
        for &precision in precisions(file) {
            let text = source_for(file, precision, &shape, false, false);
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

/// The buffers and textures that each entry point of `text` uses, by name.
fn buffers_used(text: &str) -> Vec<(String, Vec<String>)> {
    let module = naga::front::wgsl::parse_str(text).unwrap();
    let info =
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap();
    let names = |i: usize| {
        let used = info.get_entry_point(i);
        module
            .global_variables
            .iter()
            .filter(|(h, g)| g.space != naga::AddressSpace::Uniform && !used[*h].is_empty())
            .filter_map(|(_, g)| g.name.clone())
            .collect()
    };
    module.entry_points.iter().enumerate().map(|(i, e)| (e.name.clone(), names(i))).collect()
}

/// The u64 pairs replace the line that writes a vec4 and those that read a vec4 or an aligned
/// pair of scalars, in f32 only, and every row of the input and the output goes through them:
/// each entry point of FK, the Jacobian and the dynamics binds the input and the output through
/// their u64 views alone (one binding bound twice in an entry point is refused by naga, as the
/// experiment that wrote `output4` beside `output_pairs` found).
#[test]
fn u64_pairs_carry_every_row_in_f32_only() {
    let shape = Shape { dof: 7, ..Shape::default() };
    for (file, input, plain_input) in [
        (ShaderFile::Fk, "input_pairs", "input4"),
        (ShaderFile::Jacobian, "input_pairs", "input4"),
        (ShaderFile::Dynamics, "input_u64", "input"),
    ] {
        for (entry, used) in buffers_used(&source_for(file, Precision::F32, &shape, true, false)) {
            assert_eq!(used, [input, "output_pairs"], "{} {entry}: paired", file.name());
        }
        for (entry, used) in buffers_used(&source_for(file, Precision::F32, &shape, false, false)) {
            assert_eq!(used, [plain_input, "output4"], "{} {entry}: unpaired", file.name());
        }
        let f64 = source_for(file, Precision::F64, &shape, true, false);
        assert_eq!(
            f64,
            source_for(file, Precision::F64, &shape, false, false),
            "{}: f64 is unchanged",
            file.name()
        );
    }
}

/// Where the input is read as texels, every entry point of FK, the Jacobian and the dynamics
/// reads its whole input through the texture of as many scalars a texel as the host copies into
/// it (`input_texel_scalars`, which the host's texel format follows: 4 for FK's and the
/// Jacobian's vec4s, 2 for the dynamics' pairs), paired output or not; the other files and f64
/// are unchanged.
#[test]
fn texels_carry_every_input_row_in_f32_only() {
    let shape = Shape { dof: 7, ..Shape::default() };
    for file in ShaderFile::ALL {
        let scalars = match file {
            ShaderFile::Fk | ShaderFile::Jacobian => Some(4),
            ShaderFile::Dynamics => Some(2),
            _ => None,
        };
        assert_eq!(input_texel_scalars(file), scalars, "{}", file.name());
        for paired in [true, false] {
            let output = if paired { "output_pairs" } else { "output4" };
            let text = source_for(file, Precision::F32, &shape, paired, true);
            match input_texel_scalars(file) {
                Some(n) => {
                    for (entry, mut used) in buffers_used(&text) {
                        let texture = format!("input_texels{n}");
                        used.sort();
                        assert_eq!(used, [texture.as_str(), output], "{} {entry}", file.name());
                    }
                }
                None => assert!(
                    text == source_for(file, Precision::F32, &shape, paired, false),
                    "{}",
                    file.name()
                ),
            }
            if precisions(file).contains(&Precision::F64) {
                let f64 = source_for(file, Precision::F64, &shape, paired, true);
                assert!(
                    f64 == source_for(file, Precision::F64, &shape, paired, false),
                    "{}: f64",
                    file.name()
                );
            }
        }
    }
}

/// Every entry point runs `WORKGROUP` invocations a workgroup, the count by which the host
/// dispatches (and IK sizes its workgroup's slots): one number, in io.wgsl and the host, that a
/// change to either alone would break (a dispatch short of the batch, or IK's slots overrun).
#[test]
fn every_entry_point_has_the_hosts_workgroup_size() {
    for file in ShaderFile::ALL {
        for &precision in precisions(file) {
            let text = source(file, precision);
            let module = naga::front::wgsl::parse_str(&text).unwrap();
            assert!(!module.entry_points.is_empty(), "{}", file.name());
            for entry in &module.entry_points {
                assert_eq!(
                    entry.workgroup_size,
                    [WORKGROUP as u32, 1, 1],
                    "{} ({}): {}",
                    file.name(),
                    precision.name(),
                    entry.name
                );
            }
        }
    }
}
