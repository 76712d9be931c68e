// Test helper: writes seeded random SIO-Net weights (a preset) as safetensors, for pipeline tests that need a
// network but not a trained one. usage: make_random_weights <preset> <seed> <out.safetensors>
#include "engine/model/weights.h"

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: make_random_weights <lite|paper> <seed> <out.safetensors>\n");
        return 2;
    }
    try {
        const auto w = engine::model::random_weights(engine::model::preset(argv[1]), std::stoull(argv[2]));
        engine::model::save_weights(argv[3], w);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_random_weights: %s\n", e.what());
        return 1;
    }
    return 0;
}
