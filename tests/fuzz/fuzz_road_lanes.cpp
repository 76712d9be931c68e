// Fuzz harness: a shard's road_lanes.json as `sio-mapper merge` reads it (read_shard_lanes in stages.cpp: parse,
// then lanes_from_json). Fine: pipeline::InputError (the parse failure is the caller's InputError too).
#include "fuzz_common.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/shards.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(data, data + size);
    } catch (const nlohmann::json::exception&) {
        return 0;  // stages.cpp: InputError "unreadable lane list"
    }
    sio_fuzz::expect_only<pipeline::InputError>([&] { (void)pipeline::lanes_from_json(j, "road_lanes.json"); });
    return 0;
}
