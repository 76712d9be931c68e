// Convolution-family references against direct sums written independently, on odd shapes.
#include "engine/reference/conv2d.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "engine/reference/norm.h"
#include "test_util.h"

namespace engine::reference {
namespace {

using testing::max_abs_diff;
using testing::random_tensor;

// out[n,o,y,x] = b[o] + sum_{c,ky,kx} w[o,c,ky,kx] in[n,c,y s + ky - p, x s + kx - p] (zero outside).
Tensor naive_conv(const Tensor& in, const Tensor& w, const Tensor& b, int64_t s, int64_t p) {
    const int64_t N = in.dim(0), C = in.dim(1), H = in.dim(2), W = in.dim(3);
    const int64_t O = w.dim(0), KH = w.dim(2), KW = w.dim(3);
    const int64_t OH = (H + 2 * p - KH) / s + 1, OW = (W + 2 * p - KW) / s + 1;
    Tensor out({N, O, OH, OW});
    for (int64_t n = 0; n < N; ++n)
        for (int64_t o = 0; o < O; ++o)
            for (int64_t y = 0; y < OH; ++y)
                for (int64_t x = 0; x < OW; ++x) {
                    double sum = b.data[o];
                    for (int64_t c = 0; c < C; ++c)
                        for (int64_t ky = 0; ky < KH; ++ky)
                            for (int64_t kx = 0; kx < KW; ++kx) {
                                const int64_t iy = y * s + ky - p, ix = x * s + kx - p;
                                if (iy < 0 || iy >= H || ix < 0 || ix >= W) continue;
                                sum += static_cast<double>(w.data[((o * C + c) * KH + ky) * KW + kx]) *
                                       in.data[((n * C + c) * H + iy) * W + ix];
                            }
                    out.data[((n * O + o) * OH + y) * OW + x] = static_cast<float>(sum);
                }
    return out;
}

// Gather form of the transposed convolution: out[o, Y, X] sums in[c, y, x] w[c, o, Y + p - y s, X + p - x s].
Tensor naive_conv_transpose(const Tensor& in, const Tensor& w, const Tensor& b, int64_t s, int64_t p) {
    const int64_t N = in.dim(0), C = in.dim(1), H = in.dim(2), W = in.dim(3);
    const int64_t O = w.dim(1), KH = w.dim(2), KW = w.dim(3);
    const int64_t OH = (H - 1) * s - 2 * p + KH, OW = (W - 1) * s - 2 * p + KW;
    Tensor out({N, O, OH, OW});
    for (int64_t n = 0; n < N; ++n)
        for (int64_t o = 0; o < O; ++o)
            for (int64_t Y = 0; Y < OH; ++Y)
                for (int64_t X = 0; X < OW; ++X) {
                    double sum = b.data[o];
                    for (int64_t c = 0; c < C; ++c)
                        for (int64_t y = 0; y < H; ++y)
                            for (int64_t x = 0; x < W; ++x) {
                                const int64_t ky = Y + p - y * s, kx = X + p - x * s;
                                if (ky < 0 || ky >= KH || kx < 0 || kx >= KW) continue;
                                sum += static_cast<double>(w.data[((c * O + o) * KH + ky) * KW + kx]) *
                                       in.data[((n * C + c) * H + y) * W + x];
                            }
                    out.data[((n * O + o) * OH + Y) * OW + X] = static_cast<float>(sum);
                }
    return out;
}

TEST(Conv2d, HandComputedOnesKernelCountsNeighbours) {
    const Tensor x({1, 1, 3, 3}, 1.0f), w({1, 1, 3, 3}, 1.0f);
    const Tensor y = conv2d(x, w, nullptr, 1, 1);
    const std::vector<float> expect{4, 6, 4, 6, 9, 6, 4, 6, 4};
    EXPECT_EQ(y.shape, (Shape{1, 1, 3, 3}));
    EXPECT_EQ(y.data, expect);
    const Tensor y2 = conv2d(x, w, nullptr, 2, 1);  // stride 2 keeps the corners only
    EXPECT_EQ(y2.data, (std::vector<float>{4, 4, 4, 4}));
}

TEST(Conv2d, MatchesDirectSumOnOddShapes) {
    std::mt19937 rng(7);
    struct Case {
        int64_t n, c, o, h, w, k, s, p;
    };
    const Case cases[] = {{1, 1, 1, 1, 1, 1, 1, 0},   {1, 3, 5, 7, 7, 3, 1, 1},   {2, 7, 13, 13, 11, 3, 2, 1},
                          {1, 5, 3, 13, 13, 5, 2, 2}, {1, 2, 3, 63, 65, 3, 2, 1}, {1, 1, 2, 65, 63, 3, 1, 1},
                          {2, 3, 4, 16, 16, 4, 4, 0}, {1, 4, 6, 9, 9, 2, 1, 0},   {1, 2, 3, 7, 9, 3, 2, 2},
                          {1, 1, 1, 2, 3, 1, 3, 1}};
    for (const Case& c : cases) {
        const Tensor x = random_tensor({c.n, c.c, c.h, c.w}, rng);
        const Tensor w = random_tensor({c.o, c.c, c.k, c.k}, rng);
        const Tensor b = random_tensor({c.o}, rng);
        const Tensor got = conv2d(x, w, &b, c.s, c.p);
        EXPECT_LE(max_abs_diff(got, naive_conv(x, w, b, c.s, c.p)), 1e-6)
            << "c=" << c.c << " o=" << c.o << " h=" << c.h << " w=" << c.w << " k=" << c.k << " s=" << c.s;
    }
}

TEST(Conv2d, FusedActivationEqualsSeparateActivation) {
    std::mt19937 rng(8);
    const Tensor x = random_tensor({1, 3, 7, 7}, rng), w = random_tensor({5, 3, 3, 3}, rng),
                 b = random_tensor({5}, rng);
    Tensor plain = conv2d(x, w, &b, 1, 1);
    activate_inplace(plain, {Activation::relu});
    EXPECT_EQ(conv2d(x, w, &b, 1, 1, {Activation::relu}).data, plain.data);
}

TEST(Conv2d, RejectsMismatchedChannels) {
    EXPECT_THROW(conv2d(Tensor({1, 3, 5, 5}), Tensor({2, 4, 3, 3}), nullptr, 1, 1), Error);
    EXPECT_THROW(conv2d(Tensor({1, 3, 5, 5}), Tensor({2, 3, 3, 3}), nullptr, 0, 1), Error);
}

TEST(ConvTranspose2d, HandComputedTwoByTwoStrideTwo) {
    // One input pixel per channel paints its 2x2 kernel into its own output block.
    Tensor x({1, 1, 1, 2}, std::vector<float>{1.0f, 2.0f});
    Tensor w({1, 1, 2, 2}, std::vector<float>{1, 2, 3, 4});
    Tensor b({1}, std::vector<float>{0.5f});
    const Tensor y = conv_transpose2d(x, w, &b, 2, 0);
    EXPECT_EQ(y.shape, (Shape{1, 1, 2, 4}));
    EXPECT_EQ(y.data, (std::vector<float>{1.5f, 2.5f, 2.5f, 4.5f, 3.5f, 4.5f, 6.5f, 8.5f}));
}

TEST(ConvTranspose2d, MatchesGatherFormOnOddShapes) {
    std::mt19937 rng(9);
    struct Case {
        int64_t c, o, h, w, k, s, p;
    };
    const Case cases[] = {{1, 1, 1, 1, 2, 2, 0},
                          {3, 5, 7, 13, 2, 2, 0},
                          {7, 3, 5, 5, 3, 2, 1},
                          {2, 4, 9, 7, 4, 2, 1},
                          {1, 2, 13, 13, 3, 1, 1}};
    for (const Case& c : cases) {
        const Tensor x = random_tensor({2, c.c, c.h, c.w}, rng);
        const Tensor w = random_tensor({c.c, c.o, c.k, c.k}, rng);
        const Tensor b = random_tensor({c.o}, rng);
        EXPECT_LE(max_abs_diff(conv_transpose2d(x, w, &b, c.s, c.p), naive_conv_transpose(x, w, b, c.s, c.p)), 1e-6)
            << "c=" << c.c << " o=" << c.o << " k=" << c.k << " s=" << c.s << " p=" << c.p;
    }
}

TEST(PixelShuffle, FollowsTorchChannelOrder) {
    // Channel c r^2 + i r + j lands at sub-pixel (i, j); values encode their source channel and pixel.
    const int64_t r = 2, c = 3, h = 2, w = 3;
    Tensor x({1, c * r * r, h, w});
    for (int64_t k = 0; k < x.numel(); ++k) x.data[k] = static_cast<float>(k);
    const Tensor y = pixel_shuffle(x, r);
    ASSERT_EQ(y.shape, (Shape{1, c, h * r, w * r}));
    for (int64_t ch = 0; ch < c; ++ch)
        for (int64_t Y = 0; Y < h * r; ++Y)
            for (int64_t X = 0; X < w * r; ++X) {
                const int64_t src = ((ch * r * r + (Y % r) * r + X % r) * h + Y / r) * w + X / r;
                EXPECT_EQ(y.data[(ch * h * r + Y) * w * r + X], static_cast<float>(src));
            }
    EXPECT_THROW(pixel_shuffle(Tensor({1, 6, 2, 2}), 2), Error);
}

TEST(SubpixelUpStep, ReproducesAnyConvTranspose2x2Stride2) {
    // conv(k x k, pad k/2) to 4 OC + pixel_shuffle(2) is a superset of ConvTranspose2d(k=2, s=2): with the
    // converted weights (only the centre tap non-zero) both give the same image.
    std::mt19937 rng(10);
    for (const int64_t kernel : {1, 3}) {
        const std::vector<std::array<int64_t, 4>> shapes{{1, 1, 1, 1}, {5, 3, 7, 13}, {16, 8, 4, 4}};
        for (const auto& [ic, oc, h, w] : shapes) {
            const Tensor x = random_tensor({2, ic, h, w}, rng);
            const Tensor wt = random_tensor({ic, oc, 2, 2}, rng), bt = random_tensor({oc}, rng);
            const ConvWeights sub = conv_transpose2x2_as_subpixel(wt, &bt, kernel);
            const Tensor via_shuffle = pixel_shuffle(conv2d(x, sub.weight, &sub.bias, 1, kernel / 2), 2);
            EXPECT_LE(max_abs_diff(via_shuffle, conv_transpose2d(x, wt, &bt, 2, 0)), 1e-6)
                << "kernel=" << kernel << " ic=" << ic << " oc=" << oc;
        }
    }
}

TEST(FoldBatchNorm, FoldedConvEqualsConvThenBatchNorm) {
    std::mt19937 rng(11);
    const Tensor x = random_tensor({2, 5, 9, 7}, rng), w = random_tensor({13, 5, 3, 3}, rng);
    const Tensor b = random_tensor({13}, rng), gamma = random_tensor({13}, rng, 0.5f, 1.5f);
    const Tensor beta = random_tensor({13}, rng), mean = random_tensor({13}, rng),
                 var = random_tensor({13}, rng, 0.1f, 2.0f);
    const Tensor two_step = batch_norm_inference(conv2d(x, w, &b, 2, 1), gamma, beta, mean, var, 1e-5);
    const ConvWeights f = fold_batch_norm(w, &b, gamma, beta, mean, var, 1e-5);
    EXPECT_LE(max_abs_diff(conv2d(x, f.weight, &f.bias, 2, 1), two_step), 2e-5);
}

}  // namespace
}  // namespace engine::reference
