#include "engine/ops/eltwise.h"
#include "engine/vk/recorder.h"
#include "vk_env.h"

#include <gtest/gtest.h>

using namespace engine;

TEST(Recorder, HundredDependentDispatchesInOneSubmitSeeEachOthersWrites) {
    vk::Context& ctx = sio_test::context();
    vk::Buffer buf(ctx, 1024 * 4);
    const vk::BufferSlice y{&buf, 0, 1024 * 4};
    std::vector<float> zeros(1024, 0.0f);
    vk::upload(ctx, y, zeros.data(), zeros.size() * 4);
    vk::Buffer one_buf(ctx, 1024 * 4);
    const vk::BufferSlice one{&one_buf, 0, 1024 * 4};
    std::vector<float> ones(1024, 1.0f);
    vk::upload(ctx, one, ones.data(), ones.size() * 4);

    const ops::Eltwise add(ctx, ops::EltwiseOp::Add);
    vk::Recorder rec(ctx, true);
    rec.begin();
    for (int i = 0; i < 100; ++i) add.record(rec, y, one, y, 1024, 1.0f, 1.0f, "add");
    rec.end();
    EXPECT_EQ(rec.dispatch_count(), 100u);
    rec.submit();
    rec.wait();
    std::vector<float> out(1024);
    vk::download(ctx, y, out.data(), out.size() * 4);
    for (float v : out) ASSERT_EQ(v, 100.0f);

    // The same recording replays unchanged.
    rec.run();
    vk::download(ctx, y, out.data(), out.size() * 4);
    for (float v : out) ASSERT_EQ(v, 200.0f);
    if (ctx.info().timestamps) {
        EXPECT_EQ(rec.timings().size(), 100u);
        EXPECT_GT(rec.device_ms(), 0.0);
    }
}

TEST(Recorder, RejectsBindingAndPushMismatches) {
    vk::Context& ctx = sio_test::context();
    vk::KernelDesc d;
    d.shader = "eltwise";
    d.bindings = {vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage};
    d.push_bytes = 12;
    d.local_size = {256, 1, 1};
    d.spec = {0, 0};
    const vk::Kernel& k = ctx.kernels().get(d);
    vk::Buffer buf(ctx, 256);
    const vk::BufferSlice s{&buf, 0, 256};
    vk::Recorder rec(ctx);
    rec.begin();
    struct P12 {
        uint32_t a, b, c;
    } p12{};
    struct P8 {
        uint32_t a, b;
    } p8{};
    EXPECT_THROW(rec.dispatch(k, {s, s}, p12, {1, 1, 1}), vk::Error);
    EXPECT_THROW(rec.dispatch(k, {s, s, s}, p8, {1, 1, 1}), vk::Error);
    rec.end();
    EXPECT_THROW(rec.dispatch(k, {s, s, s}, p12, {1, 1, 1}), vk::Error) << "dispatch outside a recording";
}

TEST(Recorder, CopyAndFillAreOrderedWithDispatches) {
    vk::Context& ctx = sio_test::context();
    vk::Buffer a(ctx, 64 * 4), b(ctx, 64 * 4);
    const vk::BufferSlice sa{&a, 0, 64 * 4}, sb{&b, 0, 64 * 4};
    const ops::Eltwise twice(ctx, ops::EltwiseOp::Unary);
    vk::Recorder rec(ctx);
    rec.begin();
    rec.fill(sa, 0x40400000u);  // 3.0f
    twice.record(rec, sa, sa, sa, 64, 2.0f);
    rec.copy(sa, sb);
    twice.record(rec, sb, sb, sb, 64, 0.5f);
    rec.run();
    std::vector<float> va(64), vb(64);
    vk::download(ctx, sa, va.data(), 256);
    vk::download(ctx, sb, vb.data(), 256);
    EXPECT_EQ(va[17], 6.0f);
    EXPECT_EQ(vb[63], 3.0f);
}
