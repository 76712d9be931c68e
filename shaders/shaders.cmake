# Every shader variant: sio_shader(<registry name> <source> [DEFINES ...]).
# Runtime choices (activation, bias, local size) are specialization constants, not variants.
sio_shader(gemm_lvp gemm_lvp.comp)
sio_shader(gemm_tiled gemm_tiled.comp)
sio_shader(eltwise eltwise.comp)
