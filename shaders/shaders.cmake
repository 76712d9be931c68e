# Every shader variant: sio_shader(<registry name> <source> [DEFINES ...]).
# Runtime choices (activation, bias, local size) are specialization constants; layouts that change the
# declared buffer types are #define variants of the same source.
# tiled_a16 / tiled_b16: the GPU variant with its weight operand (A or B) stored as fp16 (GemmOptions::half).
foreach(v lvp tiled tiled_a16 tiled_b16)
  string(REGEX REPLACE "_.*" "" src "${v}")
  set(defs "")
  if(v STREQUAL "tiled_a16")
    set(defs A_F16=1)
  elseif(v STREQUAL "tiled_b16")
    set(defs B_F16=1)
  endif()
  sio_shader(gemm_${v} gemm_${src}.comp DEFINES ${defs})
  sio_shader(gemm_${v}_ps_nchw gemm_${src}.comp DEFINES ${defs} PS_NCHW=1)
  sio_shader(gemm_${v}_ps_nhwc gemm_${src}.comp DEFINES ${defs} PS_NHWC=1)
  sio_shader(gemm_${v}_ps_rows_nchw gemm_${src}.comp DEFINES ${defs} PS_ROWS_NCHW=1)
  sio_shader(gemm_${v}_rows_nchw gemm_${src}.comp DEFINES ${defs} ROWS_NCHW=1)
endforeach()
# Implicit 3x3 convolutions (no im2col) for CPU devices: plain NCHW output and through PixelShuffle(2).
sio_shader(gemm_lvp_conv3 gemm_lvp.comp DEFINES CONV3=1)
sio_shader(gemm_lvp_conv3_ps_nchw gemm_lvp.comp DEFINES CONV3=1 PS_NCHW=1)
# The patch embedding reading the image directly (no unfold), for CPU devices.
sio_shader(gemm_lvp_patch gemm_lvp.comp DEFINES PATCH_A=1)
# Implicit 3x3 convolutions over NHWC features (no im2col), pixel rows: plain and through PixelShuffle(2).
sio_shader(gemm_lvp_nhwc3 gemm_lvp.comp DEFINES NHWC3_A=1)
sio_shader(gemm_lvp_nhwc3_ps_nhwc gemm_lvp.comp DEFINES NHWC3_A=1 PS_NHWC=1)
sio_shader(gemm_lvp_nhwc3_ps_rows_nchw gemm_lvp.comp DEFINES NHWC3_A=1 PS_ROWS_NCHW=1)
sio_shader(gemm_lvp_nhwc3_rows_nchw gemm_lvp.comp DEFINES NHWC3_A=1 ROWS_NCHW=1)
sio_shader(eltwise eltwise.comp)
sio_shader(im2col im2col.comp)
sio_shader(input_prep input_prep.comp)
sio_shader(road_tokens road_tokens.comp)
sio_shader(layernorm layernorm.comp)
sio_shader(attention attention.comp)
# CPU devices: the head width compiled in, so llvmpipe unrolls the loops over it and keeps q and the
# accumulator in registers (a subgroup-broadcast variant that shares K/V fetches across the subgroup measured
# 10x slower there and was dropped).
foreach(dh4 RANGE 1 32)
  sio_shader(attention_dh${dh4} attention.comp DEFINES DH4=${dh4}u)
endforeach()
# Direct 3x3 convolutions (stride 1 / 2, weights read as lane-uniform texels) for CPU devices, plain and through
# PixelShuffle(2).
sio_shader(conv2d_lvp conv2d_lvp.comp)
sio_shader(conv2d_lvp_ps conv2d_lvp.comp DEFINES PS=1)
