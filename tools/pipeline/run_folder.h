#pragma once
// A run's output folder and its manifest (run.json): the inputs and settings that decide the lane images (the
// fingerprint), stage status and results. A folder holding another run's fingerprint is refused, so batches of
// two runs never mix; a folder with the same fingerprint resumes.
#include "config.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace pipeline {

// The settings that decide the lane images. Paths are canonical, so ../shared/x and /work/shared/x name the same
// input; mapping settings (threshold, --mapper) are left out: they act on saved lane images.
nlohmann::json fingerprint_of(const RunConfig& config);

struct RunFolder {
    std::filesystem::path dir;
    std::filesystem::path lanes_dir;  // dir/lanes: the batch files
    std::filesystem::path manifest_path;
    nlohmann::json manifest;
};

// Creates dir and dir/lanes, reads or starts the manifest and writes it back (atomically). InputError when the
// folder is not writable, its manifest unreadable, or it holds a run with another fingerprint.
// region_key (when not null) joins the fingerprint as "region": what the region's preparation decided beyond
// the config.
RunFolder open_run_folder(const RunConfig& config, const nlohmann::json& region_key = nullptr);

// Marks the stages done and records the result, the mapping settings and the metrics (null: none) in run.json.
void finish_run_folder(RunFolder& folder, const RunConfig& config, const RunResult& result,
                       const std::string& lane_source, const nlohmann::json& metrics);

}  // namespace pipeline
