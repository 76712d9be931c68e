// Multi-head self-attention against an explicit double-precision computation with full score matrices.
#include "engine/reference/attention.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/reference/gemm.h"
#include "test_util.h"

namespace engine::reference {
namespace {

using testing::max_abs_diff;
using testing::random_tensor;
using Matrix = std::vector<std::vector<double>>;

// rows x W^T + b for one sample, in double.
Matrix project(const Tensor& x, int64_t sample, const Tensor& w, int64_t row0, const Tensor& b, int64_t d) {
    const int64_t t = x.dim(1), in = x.dim(2);
    Matrix out(t, std::vector<double>(d));
    for (int64_t i = 0; i < t; ++i)
        for (int64_t o = 0; o < d; ++o) {
            double s = b.data[row0 + o];
            for (int64_t c = 0; c < in; ++c)
                s += static_cast<double>(x.data[(sample * t + i) * in + c]) * w.data[(row0 + o) * in + c];
            out[i][o] = s;
        }
    return out;
}

Tensor explicit_mha(const Tensor& x, const Tensor& w_in, const Tensor& b_in, const Tensor& w_out, const Tensor& b_out,
                    int64_t heads) {
    const int64_t n = x.dim(0), t = x.dim(1), d = x.dim(2), dh = d / heads;
    Tensor out(x.shape);
    for (int64_t s = 0; s < n; ++s) {
        const Matrix q = project(x, s, w_in, 0, b_in, d), k = project(x, s, w_in, d, b_in, d);
        const Matrix v = project(x, s, w_in, 2 * d, b_in, d);
        Matrix att(t, std::vector<double>(d, 0.0));
        for (int64_t h = 0; h < heads; ++h) {
            Matrix scores(t, std::vector<double>(t));  // the full T x T matrix, on purpose
            for (int64_t i = 0; i < t; ++i)
                for (int64_t j = 0; j < t; ++j) {
                    double dot = 0.0;
                    for (int64_t c = h * dh; c < (h + 1) * dh; ++c) dot += q[i][c] * k[j][c];
                    scores[i][j] = std::exp(dot / std::sqrt(static_cast<double>(dh)));
                }
            for (int64_t i = 0; i < t; ++i) {
                double z = 0.0;
                for (int64_t j = 0; j < t; ++j) z += scores[i][j];
                for (int64_t j = 0; j < t; ++j)
                    for (int64_t c = h * dh; c < (h + 1) * dh; ++c) att[i][c] += scores[i][j] / z * v[j][c];
            }
        }
        for (int64_t i = 0; i < t; ++i)
            for (int64_t o = 0; o < d; ++o) {
                double acc = b_out.data[o];
                for (int64_t c = 0; c < d; ++c) acc += att[i][c] * w_out.data[o * d + c];
                out.data[(s * t + i) * d + o] = static_cast<float>(acc);
            }
    }
    return out;
}

TEST(MultiHeadSelfAttention, MatchesExplicitDoubleComputation) {
    std::mt19937 rng(20);
    struct Case {
        int64_t n, t, d, heads;
    };
    for (const Case c :
         {Case{1, 1, 4, 1}, Case{2, 7, 12, 3}, Case{1, 13, 16, 4}, Case{1, 65, 8, 2}, Case{1, 19, 10, 5}}) {
        const Tensor x = random_tensor({c.n, c.t, c.d}, rng);
        const Tensor w_in = random_tensor({3 * c.d, c.d}, rng), b_in = random_tensor({3 * c.d}, rng);
        const Tensor w_out = random_tensor({c.d, c.d}, rng), b_out = random_tensor({c.d}, rng);
        const Tensor got = multi_head_self_attention(x, w_in, &b_in, w_out, &b_out, c.heads);
        EXPECT_LE(max_abs_diff(got, explicit_mha(x, w_in, b_in, w_out, b_out, c.heads)), 2e-6)
            << "t=" << c.t << " d=" << c.d << " heads=" << c.heads;
    }
}

TEST(MultiHeadSelfAttention, SingleTokenAttendsToItself) {
    // With one token the softmax is exactly 1: the result is out_proj(v_proj(x)).
    std::mt19937 rng(21);
    const int64_t d = 6;
    const Tensor x = random_tensor({1, 1, d}, rng), w_in = random_tensor({3 * d, d}, rng),
                 b_in = random_tensor({3 * d}, rng);
    const Tensor w_out = random_tensor({d, d}, rng), b_out = random_tensor({d}, rng);
    Tensor w_v({d, d}), b_v({d});
    std::copy(w_in.data.begin() + 2 * d * d, w_in.data.end(), w_v.data.begin());
    std::copy(b_in.data.begin() + 2 * d, b_in.data.end(), b_v.data.begin());
    const Tensor expect = linear(linear(x, w_v, &b_v), w_out, &b_out);
    EXPECT_LE(max_abs_diff(multi_head_self_attention(x, w_in, &b_in, w_out, &b_out, 2), expect), 1e-6);
}

TEST(ScaledDotProductAttention, StableForHugeScores) {
    // Scores of ~1e6 overflow a softmax without the max subtraction; the stable one picks the best key.
    const int64_t t = 5, d = 2;
    Tensor q({1, t, d}, 1000.0f), k({1, t, d}), v({1, t, d});
    for (int64_t j = 0; j < t; ++j) {
        k.data[j * d] = k.data[j * d + 1] = static_cast<float>(j);  // key 4 scores highest for every query
        v.data[j * d] = static_cast<float>(10 * j);
        v.data[j * d + 1] = static_cast<float>(-j);
    }
    const Tensor out = scaled_dot_product_attention(q, k, v, 1);
    for (int64_t i = 0; i < t; ++i) {
        EXPECT_EQ(out.data[i * d], 40.0f);
        EXPECT_EQ(out.data[i * d + 1], -4.0f);
    }
}

TEST(ScaledDotProductAttention, EqualKeysAverageTheValues) {
    std::mt19937 rng(22);
    const int64_t t = 13, d = 8;
    const Tensor q = random_tensor({1, t, d}, rng), v = random_tensor({1, t, d}, rng);
    Tensor k({1, t, d}, 0.3f);
    const Tensor out = scaled_dot_product_attention(q, k, v, 4);
    for (int64_t c = 0; c < d; ++c) {
        double mean = 0.0;
        for (int64_t j = 0; j < t; ++j) mean += v.data[j * d + c];
        mean /= t;
        for (int64_t i = 0; i < t; ++i) EXPECT_NEAR(out.data[i * d + c], mean, 1e-6);
    }
}

TEST(MultiHeadSelfAttention, StackedSeparateProjectionsMatchInProj) {
    std::mt19937 rng(23);
    const int64_t d = 8;
    const Tensor wq = random_tensor({d, d}, rng), wk = random_tensor({d, d}, rng), wv = random_tensor({d, d}, rng);
    const Tensor w_in = stack_qkv(wq, wk, wv);
    ASSERT_EQ(w_in.shape, (Shape{3 * d, d}));
    EXPECT_EQ(w_in.data[d * d + 3], wk.data[3]);
    EXPECT_EQ(w_in.data[2 * d * d + 5], wv.data[5]);
    EXPECT_THROW(multi_head_self_attention(Tensor({1, 3, d}), w_in, nullptr, Tensor({d, d}), nullptr, 3), Error);
}

}  // namespace
}  // namespace engine::reference
