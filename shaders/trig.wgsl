// A measurement kernel: x (1) → (our sin, our cos, the driver's f32 sin, the driver's f32 cos),
// so that tests can state what each driver's builtins give beside our own.

@compute @workgroup_size(WORKGROUP)
fn sincos_kernel(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) { return; }
    let x = input[i];
    let ours = sincos(x);
    output[4u * i] = ours.x;
    output[4u * i + 1u] = ours.y;
    output[4u * i + 2u] = real(sin(f32(x)));
    output[4u * i + 3u] = real(cos(f32(x)));
}
