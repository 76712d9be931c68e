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

// An exclusive flock(2) on dir/run.lock while the value lives, so two runs never compute the same folder's batches.
// The file names the holder (pid and host); the kernel frees the lock when the holder dies, however it dies, so a
// stale file from a killed run locks nothing.
class RunLock {
public:
    RunLock() = default;
    // InputError naming the holder when another process holds the folder, or when the lock file cannot be made.
    explicit RunLock(const std::filesystem::path& dir);
    ~RunLock();
    RunLock(RunLock&& other) noexcept;
    RunLock& operator=(RunLock&& other) noexcept;
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;

private:
    int fd_ = -1;
};

struct RunFolder {
    RunLock lock;  // taken before anything in the folder is read or written
    std::filesystem::path dir;
    std::filesystem::path lanes_dir;  // dir/lanes: the batch files
    std::filesystem::path manifest_path;
    nlohmann::json manifest;
};

// Creates dir and dir/lanes, locks the folder (RunLock), removes temporary files left by a killed run, reads or
// starts the manifest and writes it back (atomically). InputError when the folder is not writable, another run
// holds it, its manifest is unreadable, or it holds a run with another fingerprint.
// region_key (when not null) joins the fingerprint as "region": what the region's preparation decided beyond
// the config.
RunFolder open_run_folder(const RunConfig& config, const nlohmann::json& region_key = nullptr);

// Marks the stages done and records the result, the mapping settings and the metrics (null: none) in run.json.
void finish_run_folder(RunFolder& folder, const RunConfig& config, const RunResult& result,
                       const std::string& lane_source, const nlohmann::json& metrics);

}  // namespace pipeline
