#pragma once
// One harness for the op tests (as ncnn's test_layer or ggml's test-backend-ops): a case names its inputs
// (uploaded in order), the output buffer's initial contents, what the op must leave there (from the CPU
// reference in engine/reference) and how the op records itself; run_case uploads, records, runs, downloads and
// compares. An op's test is a list of cases:
//
//     sio_test::OpCase c{"259x132", {floats(x), floats(gamma), floats(beta)}, zeros(259 * 132), want, 2e-4};
//     c.record = [&](vk::Recorder& rec, const Slices& in, const vk::BufferSlice& out) {
//         layer_norm.record(rec, in[0], in[1], in[2], out, 259, 132);
//     };
//     EXPECT_TRUE(sio_test::run_case(c));
#include "engine/reference/tensor.h"
#include "engine/vk/memory.h"
#include "engine/vk/recorder.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace sio_test {

using Slices = std::vector<engine::vk::BufferSlice>;
using Bytes = std::vector<uint8_t>;

inline Bytes floats(const std::vector<float>& v) {
    Bytes b(v.size() * sizeof(float));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    return b;
}
inline Bytes halves(const std::vector<uint16_t>& v) {  // fp16 data (engine/ops/half.h to_half)
    Bytes b(v.size() * sizeof(uint16_t));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    return b;
}
inline std::vector<float> zeros(size_t n) { return std::vector<float>(n, 0.0f); }
// The largest magnitude: tolerances relative to a result's scale (sums of K products).
inline double max_abs(const std::vector<float>& v) {
    double m = 1e-30;
    for (const float x : v) m = std::max(m, double(std::abs(x)));
    return m;
}

struct OpCase {
    std::string name;             // printed with a failure
    std::vector<Bytes> inputs;    // uploaded in order (floats(...) for fp32 data)
    std::vector<float> output;    // the output buffer's contents before the op runs
    std::vector<float> expected;  // what the op must leave in it
    double tolerance = 1e-5;      // |got - expected| <= tolerance + relative * |expected|, per element...
    double relative = 0.0;
    std::vector<double> bounds;  // ... or these per-element bounds when given
    std::function<void(engine::vk::Recorder&, const Slices& inputs, const engine::vk::BufferSlice& output)> record;
};

// Runs the case on the test context and compares element by element; the failure names the case, the worst
// element and how many are out of bounds.
inline ::testing::AssertionResult run_case(const OpCase& c) {
    engine::vk::Context& ctx = context();
    engine::vk::Arena arena(ctx);
    // Every slice is padded to whole vec4s and never empty: the ops read texels of 4 floats.
    const auto slice = [&](size_t bytes) { return arena.allocate(std::max<size_t>((bytes + 15) / 16 * 16, 16)); };
    Slices in;
    for (const Bytes& b : c.inputs) {
        in.push_back(slice(b.size()));
        if (!b.empty()) engine::vk::upload(ctx, in.back(), b.data(), b.size());
    }
    const engine::vk::BufferSlice out = slice(std::max(c.output.size(), c.expected.size()) * sizeof(float));
    if (!c.output.empty()) engine::vk::upload(ctx, out, c.output.data(), c.output.size() * sizeof(float));
    engine::vk::Recorder rec(ctx);
    rec.begin();
    c.record(rec, in, out);
    rec.run();
    std::vector<float> got(c.expected.size());
    if (!got.empty()) engine::vk::download(ctx, out, got.data(), got.size() * sizeof(float));
    size_t bad = 0, worst = 0;
    double worst_excess = -1.0;
    for (size_t i = 0; i < got.size(); ++i) {
        const double bound = c.bounds.empty() ? c.tolerance + c.relative * std::abs(c.expected[i]) : c.bounds[i];
        const double diff = std::abs(double(got[i]) - double(c.expected[i]));
        // NaN never passes.
        const double excess = std::isnan(diff) ? 1e300 : diff - bound;
        if (excess > 0.0) ++bad;
        if (excess > worst_excess) worst_excess = excess, worst = i;
    }
    if (bad == 0) return ::testing::AssertionSuccess();
    std::ostringstream os;
    os << c.name << ": " << bad << " of " << got.size() << " elements out of bounds; worst [" << worst << "] got "
       << got[worst] << ", expected " << c.expected[worst];
    return ::testing::AssertionFailure() << os.str();
}

inline engine::reference::Tensor normal_tensor(engine::reference::Shape shape, std::mt19937& rng, float sd = 1.0f) {
    std::normal_distribution<float> d(0.0f, sd);
    engine::reference::Tensor t(std::move(shape));
    for (float& v : t.data) v = d(rng);
    return t;
}

}  // namespace sio_test
