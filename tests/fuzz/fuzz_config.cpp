// Fuzz harness: the --config TOML/INI file. sio-mapper reads it with CLI11 (main.cpp: app.set_config("--config"));
// this app has the same global options and `run`'s options with their types and checks (cmd_run.cpp, kept in step
// by hand: that file links the whole pipeline), then what `run` does with them before any input is opened:
// --shard parsed, --bbox checked, --mapper and --lanelet settings applied. Fine: CLI::Error (exit 2),
// pipeline::InputError (3).
#include "fuzz_common.h"

#include "tools/pipeline/config.h"
#include "tools/pipeline/files.h"
#include "tools/pipeline/shards.h"

#include <CLI/CLI.hpp>

namespace {

void parse_config(const std::string& path) {
    CLI::App app{"sio-mapper"};
    app.require_subcommand(1);
    app.set_config("--config", "", "config");
    std::string device;
    bool validation = false;
    app.add_option("--device", device);
    app.add_flag("--validation", validation);
    CLI::App* sub = app.add_subcommand("run", "run");
    pipeline::RunConfig cfg;
    std::vector<double> bbox;
    std::string shard;
    sub->add_option("--osm", cfg.osm)->required();
    sub->add_option("--imagery", cfg.imagery);
    sub->add_option("--imagery-crs", cfg.imagery_crs);
    sub->add_flag("--aerial-lanes", cfg.aerial_lanes);
    sub->add_option("--bbox", bbox)->delimiter(',')->expected(4);
    sub->add_option("--highways", cfg.highway_classes)->delimiter(',');
    sub->add_option("--out", cfg.out)->required();
    sub->add_option("--weights", cfg.weights);
    sub->add_option("--ground-truth", cfg.ground_truth);
    sub->add_flag("--oracle", cfg.oracle);
    sub->add_option("--batch", cfg.batch)->check(CLI::Range(1, 256));
    sub->add_flag("--fp16-weights", cfg.fp16_weights);
    sub->add_option("--stride", cfg.stride_m)->check(CLI::Range(0.5, 64.0));
    sub->add_flag("--north-up", cfg.north_up);
    sub->add_option("--threshold", cfg.threshold)->check(CLI::Range(0.0, 1.0));
    sub->add_option("--mapper", cfg.mapper_settings);
    sub->add_flag("--left-hand-traffic", cfg.left_hand_traffic);
    sub->add_option("--lanelet", cfg.lanelet_settings);
    sub->add_option("--shard", shard);
    std::vector<std::string> args{"sio-mapper", "--config", path, "run"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    app.parse(static_cast<int>(argv.size()), argv.data());
    if (!shard.empty()) cfg.shard = pipeline::parse_shard(shard);
    if (!bbox.empty() && (bbox.size() != 4 || bbox[0] >= bbox[2] || bbox[1] >= bbox[3]))
        throw pipeline::InputError("--bbox needs min_lon,min_lat,max_lon,max_lat with min < max");
    (void)pipeline::mapper_config(cfg);
    (void)pipeline::lanelet_config(cfg);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "config.toml");
    sio_fuzz::expect_only<CLI::Error, pipeline::InputError>([&] { parse_config(path); });
    return 0;
}
