#include "engine/ops/gemm_kernel.h"

#include "engine/ops/op_util.h"
#include "shaders/variants.h"

#include <string_view>

namespace engine::ops::detail {
namespace {

struct Push {
    uint32_t M, N, K4, lda4, ldb4, ldc4, stride_a4, stride_b4, stride_c4, c_base4, r_base4, ldr4, stride_r4, ps_w, ps_p;
    uint32_t conv_h, conv_w4, conv_cpitch4;
    uint32_t n_base4;                                    // gemm_lvp: first output column of the dispatch / 4
    uint32_t a_h, a_w, a_pitch4, a_ic4, a_stride, a_ow;  // nhwc3 (pixels per tile: ps_p)
};

constexpr ShaderName shader_name(Variant v, const GemmOptions& o, MapOperand m) {
    ShaderName s;
    s.add(v == Variant::Cpu ? "gemm_lvp" : "gemm_tiled");
    if (o.half == HalfOperand::A) s.add("_a16");
    if (o.half == HalfOperand::B) s.add("_b16");
    if (m == MapOperand::Conv3B) s.add("_conv3");
    if (m == MapOperand::PatchA) s.add("_patch");
    if (m == MapOperand::Nhwc3A) s.add("_nhwc3");
    if (o.out == GemmOut::PixelShuffleNchw) s.add("_ps_nchw");
    if (o.out == GemmOut::PixelShuffleNhwc) s.add("_ps_nhwc");
    if (o.out == GemmOut::PixelShuffleRowsNchw) s.add("_ps_rows_nchw");
    if (o.out == GemmOut::RowsNchw) s.add("_rows_nchw");
    return s;
}

// Why these options cannot run on this variant (nullptr: they can); the device's own limits are checked apart.
constexpr const char* unsupported(Variant v, const GemmOptions& o, MapOperand m) {
    if (o.residual && o.out != GemmOut::RowMajor) return "Gemm: a residual needs the row-major output";
    if (m == MapOperand::Conv3B &&
        (v != Variant::Cpu || (o.out != GemmOut::RowMajor && o.out != GemmOut::PixelShuffleNchw) || o.residual))
        return "Gemm: the implicit 3x3 convolution exists for the CPU variant with NCHW output only";
    if (m == MapOperand::PatchA && (v != Variant::Cpu || o.out != GemmOut::RowMajor))
        return "Gemm: the implicit patch operand exists for the CPU variant with row-major output only";
    if (m == MapOperand::Nhwc3A && (v != Variant::Cpu || o.out == GemmOut::PixelShuffleNchw || o.residual))
        return "Gemm: the implicit NHWC 3x3 operand exists for the CPU variant with pixel-row outputs only";
    if (o.half != HalfOperand::None && v == Variant::Cpu)
        return "Gemm: fp16 weights exist for the GPU variant only (lavapipe has no fp16 arithmetic: fp32 is faster "
               "there)";
    return nullptr;
}

// Every option set the constructor accepts has its shader variant in shaders.cmake: checked when this compiles.
constexpr bool every_supported_variant_exists() {
    for (const Variant v : {Variant::Cpu, Variant::Gpu})
        for (const GemmOut out : {GemmOut::RowMajor, GemmOut::PixelShuffleNchw, GemmOut::PixelShuffleNhwc,
                                  GemmOut::PixelShuffleRowsNchw, GemmOut::RowsNchw})
            for (const HalfOperand half : {HalfOperand::None, HalfOperand::A, HalfOperand::B})
                for (const MapOperand m :
                     {MapOperand::None, MapOperand::Conv3B, MapOperand::PatchA, MapOperand::Nhwc3A})
                    for (const bool residual : {false, true}) {
                        GemmOptions o;
                        o.out = out;
                        o.half = half;
                        o.residual = residual;
                        if (!unsupported(v, o, m) && !shaders::has_variant(shader_name(v, o, m).view())) return false;
                    }
    return true;
}
static_assert(every_supported_variant_exists(), "a Gemm option set has no shader variant in shaders/shaders.cmake");

void require(bool ok, const char* what, const GemmArgs& g) {
    if (!ok)
        throw vk::Error(std::string("Gemm: ") + what + " (M=" + std::to_string(g.M) + " N=" + std::to_string(g.N) +
                        " K=" + std::to_string(g.K) + ")");
}
}  // namespace

GemmKernel::GemmKernel(vk::Context& ctx, const GemmOptions& o, MapOperand map, Variant variant)
    : variant_(resolve(variant, ctx.info())), options_(o), map_(map) {
    if (const char* why = unsupported(variant_, o, map)) throw vk::Error(why);
    vk::KernelDesc d;
    if (o.half != HalfOperand::None && !ctx.info().storage_16bit)
        throw vk::Error("Gemm: fp16 weights need 16-bit storage buffers, which Vulkan device '" + ctx.info().name +
                        "' lacks");
    d.shader = std::string(shader_name(variant_, o, map).view());
    d.push_bytes = sizeof(Push);
    d.spec = {static_cast<uint32_t>(o.act), o.bias ? 1u : 0u, o.bias_per_row ? 1u : 0u, o.residual ? 1u : 0u};
    if (variant_ == Variant::Cpu) {
        d.bindings = {vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::TexelF32x4,
                      vk::Binding::TexelF32x4, vk::Binding::Storage};
        d.local_size = {64, 1, 1};
    } else {
        d.bindings = {vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage,
                      vk::Binding::Storage};
        d.local_size = {16, 16, 1};
    }
    kernel_ = &ctx.kernels().get(d);
    if (variant_ == Variant::Cpu) lvp_[3][0] = kernel_;
    desc_ = d;
    ctx_ = &ctx;
}

const vk::Kernel& GemmKernel::lvp_kernel(uint32_t subgroups, bool tail) const {
    // Built on first use: most shapes need one of these, and a lavapipe pipeline costs milliseconds to build.
    const uint32_t level = subgroups >= 8 ? 3 : subgroups >= 4 ? 2 : subgroups >= 2 ? 1 : 0;  // log2(subgroups)
    const vk::Kernel*& k = lvp_[level][tail ? 1 : 0];
    if (!k) {
        vk::KernelDesc d = desc_;
        d.local_size = {8u << level, 1, 1};
        if (tail) d.spec.push_back(1);  // TNV = 1: 32 columns per workgroup
        k = &ctx_->kernels().get(d);
    }
    return *k;
}

void GemmKernel::record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b,
                        const vk::BufferSlice& bias, const vk::BufferSlice& c, const GemmArgs& g, const MapArgs& ma,
                        const char* label, const vk::BufferSlice& residual) const {
    if (g.M == 0 || g.N == 0 || g.K == 0 || g.batch == 0) return;
    const uint32_t lda = g.lda ? g.lda : pad4(g.K), ldb = g.ldb ? g.ldb : pad4(g.N), ldc = g.ldc ? g.ldc : pad4(g.N);
    const uint32_t ldr = g.ldr ? g.ldr : ldc;
    const bool ps = options_.out != GemmOut::RowMajor;
    require(lda % 4 == 0 && ldb % 4 == 0 && ldc % 4 == 0 && ldr % 4 == 0, "pitches must be multiples of 4 floats", g);
    require(g.stride_a % 4 == 0 && g.stride_b % 4 == 0 && g.stride_c % 4 == 0 && g.stride_r % 4 == 0 &&
                g.c_base % 4 == 0 && g.r_base % 4 == 0,
            "strides and offsets must be multiples of 4 floats", g);
    require(lda >= pad4(g.K) && ldb >= pad4(g.N), "a pitch is narrower than its operand", g);
    require(ps || ldc >= pad4(g.N), "the output pitch is narrower than N", g);
    if (options_.out == GemmOut::PixelShuffleNchw)
        require(g.ps_w % 4 == 0 && g.ps_w > 0 && g.M % 4 == 0, "PixelShuffle NCHW needs ps_w % 4 == 0 and M % 4 == 0",
                g);
    if (options_.out == GemmOut::PixelShuffleNhwc || options_.out == GemmOut::PixelShuffleRowsNchw)
        require(g.ps_w > 0 && g.ps_p > 0 && g.N % 4 == 0,
                "PixelShuffle from pixel rows needs ps_w, ps_p and N % 4 == 0", g);
    if (options_.out == GemmOut::PixelShuffleRowsNchw)
        require(g.batch == 1, "PixelShuffle rows -> NCHW takes one batch entry (stride_c is the tile stride)", g);
    if (options_.out == GemmOut::RowsNchw)
        require(
            g.batch == 1 && g.ps_p > 0 && g.M % g.ps_p == 0 && g.ldc >= g.ps_p,
            "rows -> NCHW takes one batch entry, ps_p pixels per tile (M = tiles x ps_p) and a channel pitch >= ps_p",
            g);
    if ((map_ == MapOperand::PatchA))
        require(ma.conv_h % 4 == 0 && ma.conv_h > 0 && ma.conv_w % ma.conv_h == 0 && ma.conv_cpitch % 4 == 0 &&
                    g.K % (ma.conv_h * ma.conv_h) == 0 && uint64_t(g.M) * ma.conv_h * ma.conv_h <= ma.conv_cpitch,
                "patch A needs P % 4 == 0, width % P == 0, K = channels x P x P and M patches within a channel", g);
    if ((map_ == MapOperand::Nhwc3A))
        require(g.batch == 1 && g.K % 36 == 0 && ma.a_pitch % 4 == 0 && ma.a_pitch >= g.K / 9 && ma.a_h > 0 &&
                    ma.a_w > 0 && ma.a_ow > 0 && ma.a_stride > 0 && g.stride_a % 4 == 0 && g.ps_p > 0 &&
                    g.M % g.ps_p == 0,
                "nhwc3 needs batch 1, K = 9 x channels (% 4 == 0), a pixel pitch % 4 == 0 and M = tiles x ps_p output "
                "pixels",
                g);
    const uint64_t a_rows = (map_ == MapOperand::PatchA) || (map_ == MapOperand::Nhwc3A) ? 0 : g.M;
    uint64_t a_image = (map_ == MapOperand::PatchA) ? uint64_t(g.K / (ma.conv_h * ma.conv_h)) * ma.conv_cpitch : 0;
    // Up to the last channel of the last pixel: the map may be one channel range of a wider buffer.
    if ((map_ == MapOperand::Nhwc3A))
        a_image = uint64_t(g.M / g.ps_p - 1) * g.stride_a + (uint64_t(ma.a_h) * ma.a_w - 1) * ma.a_pitch + g.K / 9;
    // Elements of A and B the GEMM reads; an fp16 operand has 2 bytes an element.
    const uint64_t need_a = uint64_t(g.batch - 1) * g.stride_a + a_rows * lda + a_image;
    const uint64_t need_b = (map_ == MapOperand::Conv3B)
                                ? uint64_t(g.batch - 1) * g.stride_b + uint64_t(g.K / 12) * ma.conv_cpitch
                                : uint64_t(g.batch - 1) * g.stride_b + uint64_t(pad4(g.K)) * ldb;
    const uint64_t a_elem = options_.half == HalfOperand::A ? 2 : 4, b_elem = options_.half == HalfOperand::B ? 2 : 4;
    require(a.size >= need_a * a_elem && b.size >= need_b * b_elem, "A or B is smaller than its operand", g);
    if ((map_ == MapOperand::Conv3B))
        require(g.K % 12 == 0 && ma.conv_w % 4 == 0 && ma.conv_cpitch % 4 == 0 && ma.conv_h * ma.conv_w == g.N,
                "conv3 needs K = 12 x channels, width % 4 == 0 and N = height x width", g);
    if (!ps) {
        const uint64_t need_c =
            (g.c_base + uint64_t(g.batch - 1) * g.stride_c + uint64_t(g.M - 1) * ldc + pad4(g.N)) * 4;
        require(c.size >= need_c, "C is smaller than its operand", g);
    }
    if (options_.bias) {
        const uint32_t len = options_.bias_per_row ? g.M : g.N;
        require(bias.size >= pad4(len) * 4u, "the bias is shorter than its operand", g);
    }
    if (options_.residual) {
        const uint64_t need_r =
            (g.r_base + uint64_t(g.batch - 1) * g.stride_r + uint64_t(g.M - 1) * ldr + pad4(g.N)) * 4;
        require(residual.size >= need_r, "the residual is smaller than its operand", g);
    }
    Push p{g.M,
           g.N,
           pad4(g.K) / 4,
           lda / 4,
           ldb / 4,
           ldc / 4,
           g.stride_a / 4,
           g.stride_b / 4,
           g.stride_c / 4,
           g.c_base / 4,
           g.r_base / 4,
           ldr / 4,
           g.stride_r / 4,
           g.ps_w,
           g.ps_p,
           ma.conv_h,
           ma.conv_w / 4,
           ma.conv_cpitch / 4,
           0,
           ma.a_h,
           ma.a_w,
           ma.a_pitch / 4,
           g.K / 36,
           ma.a_stride,
           ma.a_ow};
    // Unused bindings still need a valid buffer; they are never read.
    const vk::BufferSlice bias_or_any = options_.bias ? bias : b;
    const vk::BufferSlice res_or_any = options_.residual ? residual : b;
    if (variant_ != Variant::Cpu) {
        rec.dispatch(*kernel_, {a, b, bias_or_any, res_or_any, c}, p, {div_up(g.N, 64), div_up(g.M, 64), g.batch},
                     label);
        return;
    }
    // 128 columns per workgroup; a tail of at most 64 columns goes to the 32-column kernel instead of one more
    // 128-wide workgroup (N = 784: 800 columns computed instead of 896). The two write disjoint columns.
    const uint32_t full = g.N / 128, tail = g.N - 128 * full;
    const bool split = tail > 0 && tail <= 64;
    const uint32_t cols = split ? full + div_up(tail, 32) : div_up(g.N, 128);
    // lavapipe runs a workgroup on one thread: 8 subgroups (128 rows) per workgroup unless that leaves fewer than
    // kMinGroups workgroups, then fewer subgroups down to one. The 4 x 4 bottleneck's convs at batch 8 (M = 128,
    // N = 128) were a single workgroup: one of the two cores.
    constexpr uint32_t kMinGroups = 8;
    uint32_t subgroups = 8;
    while (subgroups > 1 && uint64_t(cols) * div_up(g.M, subgroups * 16) * g.batch < kMinGroups) subgroups /= 2;
    const uint32_t rows = subgroups * 16;
    if (full > 0 || !split)
        rec.dispatch(lvp_kernel(subgroups, false), {a, b, bias_or_any, res_or_any, c}, p,
                     {split ? full : div_up(g.N, 128), div_up(g.M, rows), g.batch}, label);
    if (split) {
        p.n_base4 = full * 32;
        rec.dispatch(lvp_kernel(subgroups, true), {a, b, bias_or_any, res_or_any, c}, p,
                     {div_up(tail, 32), div_up(g.M, rows), g.batch}, label, /*independent=*/full > 0);
    }
}

}  // namespace engine::ops::detail
