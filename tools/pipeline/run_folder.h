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
    // InputError naming the holder when another process holds the folder (ending with `advice`), or when the lock
    // file cannot be made.
    explicit RunLock(const std::filesystem::path& dir,
                     const std::string& advice = "wait for it to end or use another --out folder");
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
// holds it, its manifest is unreadable, or it holds a run with another fingerprint. One exception: a folder
// marked by mark_imagery_read_failure accepts the same run whose imagery file has another size (the file was
// repaired or its copy completed), with a note; the batches it keeps were read from blocks that did read.
// region_key (when not null) joins the fingerprint as "region": what the region's preparation decided beyond
// the config.
RunFolder open_run_folder(const RunConfig& config, const nlohmann::json& region_key = nullptr);

// Records in run.json that the imagery failed to read mid-run (what GDAL said, the file's size then).
void mark_imagery_read_failure(RunFolder& folder, const std::string& message);

// Marks the stages done and records the result, the mapping settings and the metrics (null: none) in run.json.
void finish_run_folder(RunFolder& folder, const RunConfig& config, const RunResult& result,
                       const std::string& lane_source, const nlohmann::json& metrics);

}  // namespace pipeline
