// Fuzz harness: a run folder's run.json as the two places read it: open_run_folder (a run resuming its --out
// folder) and read_shard_set + merge_config (`sio-mapper merge` reading a shard's folder). The run's settings are
// fixed (all inputs empty, shard 1/1) so that a seed holding their fingerprint gets past the comparison.
// Fine: pipeline::InputError.
#include "fuzz_common.h"

#include "tools/pipeline/config.h"
#include "tools/pipeline/files.h"
#include "tools/pipeline/run_folder.h"
#include "tools/pipeline/shards.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const fs::path dir = sio_fuzz::scratch_dir() / "run";
    static const bool made = [&] {
        fs::create_directories(dir);
        const std::string lanes = "[]";
        std::ofstream(dir / "road_lanes.json") << lanes;
        return true;
    }();
    (void)made;
    pipeline::RunConfig cfg;
    cfg.out = dir.string();
    cfg.shard = {0, 1};
    const std::string manifest(reinterpret_cast<const char*>(data), size);
    auto put = [&] { std::ofstream(dir / "run.json", std::ios::binary | std::ios::trunc) << manifest; };
    put();
    sio_fuzz::expect_only<pipeline::InputError>([&] { (void)pipeline::open_run_folder(cfg); });
    put();  // open_run_folder rewrites an accepted manifest
    sio_fuzz::expect_only<pipeline::InputError>([&] {
        const std::vector<std::string> dirs{dir.string()};
        (void)pipeline::merge_config(pipeline::read_shard_set(dirs), dirs,
                                     (sio_fuzz::scratch_dir() / "merged").string());
    });
    return 0;
}
