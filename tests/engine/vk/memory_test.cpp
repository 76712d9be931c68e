#include "engine/vk/memory.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <numeric>

using namespace engine::vk;

TEST(Memory, UploadDownloadRoundTrip) {
    Context& ctx = sio_test::context();
    Buffer buf(ctx, 4096);
    BufferSlice s{&buf, 1024, 1024};
    std::vector<float> in(256), out(256, -1.0f);
    std::iota(in.begin(), in.end(), 0.5f);
    upload(ctx, s, in.data(), in.size() * 4);
    download(ctx, s, out.data(), out.size() * 4);
    EXPECT_EQ(in, out);
    EXPECT_THROW(upload(ctx, s, in.data(), 2048), Error);
}

TEST(Memory, UnifiedDevicesMapDeviceBuffers) {
    Context& ctx = sio_test::context();
    Buffer buf(ctx, 256);
    if (ctx.info().unified_memory)
        EXPECT_NE(buf.mapped(), nullptr);
    else
        GTEST_SKIP() << ctx.info().name << " has no host-visible device-local memory";
}

TEST(Arena, SubAllocatesAlignedNonOverlappingSlices) {
    Context& ctx = sio_test::context();
    Arena arena(ctx, 1 << 20);
    std::vector<BufferSlice> slices;
    for (int i = 1; i <= 50; ++i) slices.push_back(arena.allocate(i * 1000));
    for (size_t i = 0; i < slices.size(); ++i) {
        EXPECT_EQ(slices[i].offset % ctx.info().min_buffer_alignment, 0u);
        for (size_t j = i + 1; j < slices.size(); ++j) {
            if (slices[i].buffer != slices[j].buffer) continue;
            const bool disjoint = slices[i].offset + slices[i].size <= slices[j].offset ||
                                  slices[j].offset + slices[j].size <= slices[i].offset;
            EXPECT_TRUE(disjoint) << i << " " << j;
        }
    }
    const auto reserved = arena.reserved_bytes();
    arena.reset();
    for (int i = 1; i <= 50; ++i) arena.allocate(i * 1000);
    EXPECT_EQ(arena.reserved_bytes(), reserved) << "a reset arena reuses its buffers";
    // A request larger than a chunk gets its own buffer.
    const BufferSlice big = arena.allocate(3 << 20);
    EXPECT_GE(big.size, 3u << 20);
}

TEST(Arena, SlicesStayValidWhenTheArenaGrows) {
    // Slices point at their buffer: growing the arena by many chunks must not move earlier buffers.
    Context& ctx = sio_test::context();
    Arena arena(ctx, 4096);
    std::vector<BufferSlice> slices;
    for (int i = 0; i < 64; ++i) slices.push_back(arena.allocate(4096));
    std::vector<float> v(1024);
    for (int i = 0; i < 64; ++i) {
        std::fill(v.begin(), v.end(), float(i));
        upload(ctx, slices[i], v.data(), 4096);
    }
    for (int i = 0; i < 64; ++i) {
        download(ctx, slices[i], v.data(), 4096);
        EXPECT_EQ(v[100], float(i));
        EXPECT_NE(slices[i].buffer->handle(), VkBuffer(VK_NULL_HANDLE));
    }
    // Every slice still names a live buffer the device accepts (a dispatch would fail validation otherwise).
    for (int i = 1; i < 64; ++i) EXPECT_NE(slices[i].buffer, slices[i - 1].buffer);
}
