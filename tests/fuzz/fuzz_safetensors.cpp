// Fuzz harness: engine/model read_safetensors and load_weights (the container, then the config in __metadata__ and
// every tensor against it). Fine: engine::model::Error.
#include "fuzz_common.h"

#include "engine/model/safetensors.h"
#include "engine/model/weights.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "input.safetensors");
    sio_fuzz::expect_only<engine::model::Error>([&] { (void)engine::model::read_safetensors(path); });
    sio_fuzz::expect_only<engine::model::Error>([&] { (void)engine::model::load_weights(path); });
    return 0;
}
