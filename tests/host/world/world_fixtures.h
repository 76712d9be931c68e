#pragma once
// Shared test inputs: small procedural towns (cached: building them is the slow part of each test).
#include "host/world/town.h"

namespace world_test {

inline const host::world::Town& small_town() {
    static const host::world::Town town = [] {
        host::world::TownConfig cfg;
        cfg.seed = 7;
        cfg.target_road_length_m = 1500;
        return host::world::generate_town(cfg);
    }();
    return town;
}

}  // namespace world_test
