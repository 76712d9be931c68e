#include "exit_codes.h"

#include "engine/vk/context.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {
using namespace sio_cli;

template <class E>
Failure failure(const E& e) {
    return failure_of(std::make_exception_ptr(e));
}

TEST(ExitCodes, DeviceAbsenceIsFourAndAnEngineContractErrorIsAnInternalOne) {
    // Thrown where the engine finds no device: exit 4.
    engine::vk::ContextOptions options;
    try {
        engine::vk::choose_device({}, options);
        FAIL() << "no error without devices";
    } catch (...) {
        const Failure f = failure_of(std::current_exception());
        EXPECT_EQ(f.code, kNoDevice);
        EXPECT_NE(f.message.find("no Vulkan device found"), std::string::npos) << f.message;
    }
    EXPECT_EQ(failure(engine::vk::NoDeviceError("no Vulkan driver")).code, kNoDevice);
    // An op's shape error is an engine::vk::Error too, but a bug, not a missing device: exit 1, said as such.
    const Failure shape = failure(engine::vk::Error("Gemm: K must be a multiple of 4 (M=3 N=5 K=7)"));
    EXPECT_EQ(shape.code, kFailure);
    EXPECT_EQ(shape.message, "internal error: Gemm: K must be a multiple of 4 (M=3 N=5 K=7)");
}

TEST(ExitCodes, InputErrorsAreThreeAndEverythingElseOne) {
    const Failure input = failure(pipeline::InputError("a.osm: cannot open"));
    EXPECT_EQ(input.code, kBadInput);
    EXPECT_EQ(input.message, "a.osm: cannot open");
    EXPECT_EQ(failure(std::runtime_error("session: max_batch must be at least 1")).code, kFailure);
    EXPECT_EQ(failure(std::bad_alloc()).message, "out of memory");
    EXPECT_EQ(failure_of(std::make_exception_ptr(42)).code, kFailure);
    EXPECT_NE(kFailure, kNoDevice);
}

}  // namespace
