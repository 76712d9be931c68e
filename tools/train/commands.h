#pragma once
// The subcommands of sio-train: each adds its options to the app and returns the function that runs it.
#include <CLI/CLI.hpp>

#include <functional>
#include <utility>
#include <vector>

#include "tools/train/runtime.h"

namespace sio_train {

using Commands = std::vector<std::pair<CLI::App*, std::function<int()>>>;

void add_train_command(CLI::App& app, Commands& out);
void add_export_command(CLI::App& app, Commands& out);
void add_average_command(CLI::App& app, Commands& out);
void add_forward_command(CLI::App& app, Commands& out);
void add_eval_command(CLI::App& app, Commands& out);
void add_show_command(CLI::App& app, Commands& out);
void add_synth_command(CLI::App& app, Commands& out);
void add_bench_command(CLI::App& app, Commands& out);

}  // namespace sio_train
