#pragma once
// The subcommands of sio-world; each adds itself to the CLI11 app.
#include <CLI/CLI.hpp>

namespace sio_world {

void add_render(CLI::App& app);
void add_town(CLI::App& app);
void add_dataset(CLI::App& app);
void add_osm_prior(CLI::App& app);
void add_osm_offsets(CLI::App& app);

}  // namespace sio_world
