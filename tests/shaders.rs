//! Every WGSL kernel parses and validates with naga, in both precisions, without an adapter.

use screwbatch::gpu::shaders::{ShaderFile, precisions, source};

#[test]
fn every_shader_validates_in_both_precisions() {
    for file in ShaderFile::ALL {
        for &precision in precisions(file) {
            let text = source(file, precision);
            let module = naga::front::wgsl::parse_str(&text).unwrap_or_else(|e| {
                panic!("{} ({}): {}", file.name(), precision.name(), e.emit_to_string(&text))
            });
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap_or_else(|e| {
                panic!("{} ({}): {}", file.name(), precision.name(), e.emit_to_string(&text))
            });
        }
    }
}
