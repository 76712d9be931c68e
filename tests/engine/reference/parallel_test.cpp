// Threaded reference ops are bit-identical to single-threaded ones (each output has one sequential loop).
#include "engine/reference/parallel.h"

#include <gtest/gtest.h>

#include <atomic>

#include "engine/reference/attention.h"
#include "engine/reference/conv2d.h"
#include "engine/reference/gemm.h"
#include "test_util.h"

namespace engine::reference {
namespace {

using testing::random_tensor;

struct ThreadsGuard {
    explicit ThreadsGuard(int n) { set_reference_threads(n); }
    ~ThreadsGuard() { set_reference_threads(1); }
};

TEST(Parallel, ChunksCoverTheRangeOnce) {
    const ThreadsGuard guard(3);
    for (const int64_t n : {0, 1, 2, 7, 100}) {
        std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
        parallel_for(n, [&](int64_t b, int64_t e) {
            for (int64_t i = b; i < e; ++i) ++hits[static_cast<size_t>(i)];
        });
        for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
    }
    set_reference_threads(0);
    EXPECT_EQ(reference_threads(), 1);
}

TEST(Parallel, ThreadedOpsAreBitIdentical) {
    std::mt19937 rng(40);
    const Tensor x = random_tensor({2, 5, 13, 11}, rng), w = random_tensor({7, 5, 3, 3}, rng),
                 b = random_tensor({7}, rng);
    const Tensor wt = random_tensor({5, 3, 2, 2}, rng), bt = random_tensor({3}, rng);
    const Tensor tok = random_tensor({2, 17, 12}, rng), lw = random_tensor({36, 12}, rng),
                 lb = random_tensor({36}, rng);
    const Tensor ow = random_tensor({12, 12}, rng), a = random_tensor({9, 13}, rng), m = random_tensor({13, 5}, rng);
    const auto run = [&] {
        return std::vector<Tensor>{conv2d(x, w, &b, 2, 1, {Activation::silu}), conv_transpose2d(x, wt, &bt, 2, 0),
                                   linear(tok, lw, &lb), multi_head_self_attention(tok, lw, &lb, ow, nullptr, 3),
                                   gemm(a, m)};
    };
    const std::vector<Tensor> single = run();
    const ThreadsGuard guard(4);
    const std::vector<Tensor> threaded = run();
    for (size_t i = 0; i < single.size(); ++i) EXPECT_EQ(single[i].data, threaded[i].data) << "op " << i;
}

}  // namespace
}  // namespace engine::reference
