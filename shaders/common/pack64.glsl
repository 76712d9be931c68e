// llvmpipe (Mesa 22.3) writes a storage-buffer vector lane by lane and, within a lane, component by component,
// each behind its own bounds check; a vec4 stored as two 64-bit components takes half those scalar stores
// (docs/design/engine-network.md, "64-bit stores"). The including shader enables
// GL_EXT_shader_explicit_arithmetic_types_int64 (shaderInt64: ops::resolve requires it of the CPU family).
#ifndef SIO_PACK64_GLSL
#define SIO_PACK64_GLSL

u64vec2 sio_pack64(vec4 v) { return u64vec2(packUint2x32(floatBitsToUint(v.xy)), packUint2x32(floatBitsToUint(v.zw))); }
#endif
