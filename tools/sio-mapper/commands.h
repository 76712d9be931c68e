#pragma once
// The subcommands of sio-mapper. Each registers its options on the app and returns the function that runs it.
#include "exit_codes.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace pipeline {
struct RunConfig;
}

namespace sio_cli {
// The commands are a thin layer over the pipeline library: its names are used as the CLI's own.
using namespace ::pipeline;

// Options every subcommand shares.
struct Global {
    std::string device;       // index or name substring; "" = automatic (or SIO_VK_DEVICE)
    bool validation = false;  // Vulkan validation layer
};

using Runner = std::function<int()>;

Runner add_devices(CLI::App& app, const Global& global);
Runner add_run(CLI::App& app, const Global& global);
Runner add_merge(CLI::App& app, const Global& global);
Runner add_eval(CLI::App& app, const Global& global);
Runner add_demo(CLI::App& app, const Global& global);
Runner add_bench(CLI::App& app, const Global& global);
Runner add_debug(CLI::App& app, const Global& global);
Runner add_plan(CLI::App& app, const Global& global);

// The options of `run` that say what to map and how (all but --out and --shard), shared with `plan`, and the
// config they make, checked (InputError); the shipped weights filled in for a network run.
void add_run_options(CLI::App& app, RunConfig& config, std::vector<double>& bbox, std::string& layout);
RunConfig checked_run_config(const RunConfig& config, const std::vector<double>& bbox, const std::string& shard,
                             const std::string& layout);

}  // namespace sio_cli
