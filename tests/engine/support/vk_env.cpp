#include "vk_env.h"

#include <gtest/gtest.h>

#include <memory>

namespace sio_test {
namespace {

uint64_t g_expected = 0;

std::unique_ptr<engine::vk::Context>& slot() {
    static std::unique_ptr<engine::vk::Context> ctx;
    return ctx;
}

class VulkanEnvironment : public ::testing::Environment {
public:
    void TearDown() override {
        const bool validation = engine::vk::ContextOptions::from_env().validation;
        slot().reset();  // destruction also reports leaked objects to the validation layer
        if (validation) {
            EXPECT_EQ(engine::vk::Context::validation_errors(), g_expected) << "Vulkan validation errors were reported";
        }
    }
};

[[maybe_unused]] ::testing::Environment* const g_env = ::testing::AddGlobalTestEnvironment(new VulkanEnvironment);

}  // namespace

void expect_validation_errors(uint64_t n) { g_expected += n; }

engine::vk::Context& context() {
    if (!slot()) slot() = std::make_unique<engine::vk::Context>(engine::vk::ContextOptions::from_env());
    return *slot();
}

}  // namespace sio_test
