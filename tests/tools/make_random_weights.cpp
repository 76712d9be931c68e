// Test helper: writes seeded random SIO-Net weights (a preset) as safetensors, for pipeline tests that need a
// network but not a trained one. usage: make_random_weights <preset> <seed> <out.safetensors> [<image size>]
// With an image size other than 256 the file is a valid network the pipeline cannot use (it cuts 256 x 256
// tiles): a weights file of the wrong preset, for the bad-input tests.
#include "engine/model/weights.h"

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
    if (argc != 4 && argc != 5) {
        std::fprintf(stderr, "usage: make_random_weights <lite|paper> <seed> <out.safetensors> [<image size>]\n");
        return 2;
    }
    try {
        engine::model::SioNetConfig config = engine::model::preset(argv[1]);
        if (argc == 5) config.image_size = std::stoll(argv[4]);
        const auto w = engine::model::random_weights(config, std::stoull(argv[2]));
        engine::model::save_weights(argv[3], w);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_random_weights: %s\n", e.what());
        return 1;
    }
    return 0;
}
