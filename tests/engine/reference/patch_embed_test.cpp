// The patch embedding's reference against a direct sum over each patch.
#include "engine/reference/patch_embed.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace engine::reference {
namespace {

using testing::random_tensor;

TEST(PatchEmbed, EachTokenIsTheDotProductOfItsPatch) {
    std::mt19937 rng(12);
    const int64_t p = 4, c = 3, d = 5, h = 8, w = 12;
    const Tensor x = random_tensor({1, c, h, w}, rng), wt = random_tensor({d, c, p, p}, rng),
                 b = random_tensor({d}, rng);
    const Tensor tok = patch_embed(x, wt, &b);
    ASSERT_EQ(tok.shape, (Shape{1, (h / p) * (w / p), d}));
    for (int64_t gy = 0; gy < h / p; ++gy)
        for (int64_t gx = 0; gx < w / p; ++gx)
            for (int64_t o = 0; o < d; ++o) {
                double s = b.data[o];
                for (int64_t ch = 0; ch < c; ++ch)
                    for (int64_t i = 0; i < p; ++i)
                        for (int64_t j = 0; j < p; ++j)
                            s += static_cast<double>(wt.data[((o * c + ch) * p + i) * p + j]) *
                                 x.data[(ch * h + gy * p + i) * w + gx * p + j];
                EXPECT_NEAR(tok.data[(gy * (w / p) + gx) * d + o], s, 1e-5);
            }
    EXPECT_THROW(patch_embed(Tensor({1, 3, 10, 12}), wt, &b), Error);
}

}  // namespace
}  // namespace engine::reference
