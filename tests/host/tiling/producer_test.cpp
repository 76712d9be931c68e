#include "host/tiling/producer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <random>
#include <stdexcept>

using host::tiling::PreparedTile;
using host::tiling::TileBatchProducer;

namespace {

// A stand-in for tile preparation: records which tile was made, with uneven work so workers finish out of order.
struct Recorder {
    std::vector<std::atomic<int>> calls;
    explicit Recorder(std::size_t n) : calls(n) {}
    void operator()(std::size_t i, PreparedTile& t) {
        ++calls[i];
        std::this_thread::sleep_for(std::chrono::microseconds((i * 7919) % 13 * 50));
        t.index = i;
    }
};

}  // namespace

TEST(Producer, YieldsEveryTileOnceInOrder) {
    for (const std::size_t n : {0u, 1u, 7u, 8u, 103u}) {
        Recorder rec(n);
        TileBatchProducer p(n, [&](std::size_t i, PreparedTile& t) { rec(i, t); },
                            {.batch_size = 8, .num_threads = 3, .max_batches_ahead = 2});
        EXPECT_EQ(p.num_batches(), (n + 7) / 8);
        std::size_t expected = 0, batches = 0;
        while (auto b = p.next()) {
            EXPECT_EQ(b->first_index, expected);
            EXPECT_EQ(b->tiles.size(), std::min<std::size_t>(8, n - expected));
            for (const PreparedTile& t : b->tiles) EXPECT_EQ(t.index, expected++);
            ++batches;
        }
        EXPECT_EQ(expected, n);
        EXPECT_EQ(batches, p.num_batches());
        EXPECT_FALSE(p.next().has_value());  // stays exhausted
        for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(rec.calls[i].load(), 1) << "tile " << i;
    }
}

TEST(Producer, NeverRunsMoreThanTheWindowAhead) {
    const std::size_t n = 200;
    std::atomic<std::size_t> delivered_batches{0};
    std::atomic<bool> overrun{false};
    TileBatchProducer p(n,
                        [&](std::size_t i, PreparedTile& t) {
                            // Batch b starts only when b < (batches handed out) + 3; the consumer counts a batch after next()
                            // hands it out, so its count may lag by one.
                            if (i / 4 >= delivered_batches.load() + 1 + 3) overrun = true;
                            t.index = i;
                        },
                        {.batch_size = 4, .num_threads = 2, .max_batches_ahead = 3});
    std::size_t count = 0;
    while (auto b = p.next()) {
        std::this_thread::sleep_for(std::chrono::microseconds(300));  // a slow consumer
        count += b->tiles.size();
        ++delivered_batches;
    }
    EXPECT_EQ(count, n);
    EXPECT_FALSE(overrun.load());
}

TEST(Producer, StopsCleanlyMidStream) {
    Recorder rec(1000);
    auto p = std::make_unique<TileBatchProducer>(
        1000, [&](std::size_t i, PreparedTile& t) { rec(i, t); },
        host::tiling::ProducerConfig{.batch_size = 10, .num_threads = 2});
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(p->next().has_value());
    p->stop();
    EXPECT_FALSE(p->next().has_value());
    p->stop();  // idempotent
    p.reset();  // joins nothing twice
    int made = 0;
    for (const auto& c : rec.calls) made += c.load();
    EXPECT_LT(made, 1000);  // it did not run to the end
    // Destroying a producer that nobody reads from does not hang either.
    TileBatchProducer idle(1000, [&](std::size_t i, PreparedTile& t) { rec(i, t); }, {.batch_size = 10});
}

TEST(Producer, RethrowsAWorkersErrorForItsBatchOnly) {
    TileBatchProducer p(30,
                        [](std::size_t i, PreparedTile& t) {
                            if (i == 13) throw std::runtime_error("tile 13: no imagery");
                            t.index = i;
                        },
                        {.batch_size = 5, .num_threads = 2});
    std::vector<std::size_t> firsts;
    for (;;) {
        try {
            auto b = p.next();
            if (!b) break;
            firsts.push_back(b->first_index);
        } catch (const std::runtime_error& e) {
            EXPECT_STREQ(e.what(), "tile 13: no imagery");
            firsts.push_back(999);
        }
    }
    EXPECT_EQ(firsts, (std::vector<std::size_t>{0, 5, 999, 15, 20, 25}));
    EXPECT_THROW(TileBatchProducer(3, nullptr, {.batch_size = 0}), host::tiling::Error);
}

TEST(Producer, RealTilesWithRecycledBuffersMatchFreshPreparation) {
    host::tiling::LocalRoad a, b;
    a.points_local = {{-90, -10}, {0, 5}, {90, -20}};
    b.points_local = {{10, -90}, {-5, 90}};
    a.width_m = 7.0;
    b.width_m = 5.0;
    const auto net = host::tiling::make_road_network({a, b}, host::geo::LocalFrame({47.14, 9.52}));
    host::tiling::Mosaic mosaic;
    mosaic.image.create(800, 800, CV_8UC3);
    cv::randu(mosaic.image, cv::Scalar::all(0), cv::Scalar::all(255));
    mosaic.top_left_local = {-100.0, 100.0};
    const host::tiling::TilePreparer prep(net, mosaic);
    const auto specs = host::tiling::place_tiles(net, {});
    ASSERT_GT(specs.size(), 30u);
    TileBatchProducer p(prep, specs, {.batch_size = 4, .num_threads = 2, .max_batches_ahead = 2});
    std::size_t seen = 0;
    while (auto batch = p.next()) {
        for (const PreparedTile& t : batch->tiles) {
            const PreparedTile ref = prep.prepare(specs[t.index], t.index);
            ASSERT_EQ(t.index, seen++);
            ASSERT_EQ(cv::norm(t.image, ref.image, cv::NORM_INF), 0.0) << "tile " << t.index;
            ASSERT_EQ(cv::norm(t.mask, ref.mask, cv::NORM_INF), 0.0) << "tile " << t.index;
            ASSERT_EQ(t.coeffs, ref.coeffs);
            ASSERT_EQ(t.imagery_complete, ref.imagery_complete);
        }
        p.recycle(std::move(*batch));
    }
    EXPECT_EQ(seen, specs.size());
}
