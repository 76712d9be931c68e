#include "run_folder.h"

#include "files.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <regex>
#include <sys/file.h>
#include <thread>
#include <unistd.h>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The settings that decide the map: a resumed run must have the same, or its batches would mix two runs.
json fingerprint(const RunConfig& c) {
    auto file_id = [](const std::string& p) -> json {
        if (p.empty()) return nullptr;
        std::error_code ec;
        const auto size = fs::is_directory(p, ec) ? 0 : fs::file_size(p, ec);
        const uintmax_t bytes = ec ? 0 : size;
        // Canonical, so that ../shared/x and /work/shared/x name the same input.
        std::error_code ec_path;
        const fs::path canonical = fs::weakly_canonical(fs::absolute(p), ec_path);
        return {{"path", (ec_path ? fs::absolute(p) : canonical).string()}, {"bytes", bytes}};
    };
    json bbox = nullptr;
    if (c.bbox) bbox = {(*c.bbox)[0], (*c.bbox)[1], (*c.bbox)[2], (*c.bbox)[3]};
    return {{"osm", file_id(c.osm)},
            {"imagery", file_id(c.imagery)},
            {"imagery_crs", c.imagery_crs},
            {"aerial_lanes", c.aerial_lanes},
            {"bbox", bbox},
            {"weights", file_id(c.weights)},
            {"ground_truth", file_id(c.ground_truth)},
            {"oracle", c.oracle},
            {"batch", c.batch},
            {"stride_m", c.stride_m},
            {"north_up", c.north_up}};
}

// The holder's "pid N on HOST" from the lock file. A holder writes it just after taking the lock, so an empty file
// is read again for a moment before the holder is called unknown.
std::string lock_holder(int fd) {
    for (int attempt = 0; attempt < 20; ++attempt) {
        char buf[512] = {};
        const ssize_t got = ::pread(fd, buf, sizeof buf - 1, 0);
        std::string s(buf, got > 0 ? static_cast<size_t>(got) : 0);
        while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
        if (!s.empty()) return s;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return "holder unknown";
}

// Temporary files of write_file_atomic (NAME.tmp.PID) left by a run killed mid-write. Only called with the folder
// locked, so no live writer owns them; in dir only a run folder's own outputs are touched.
void remove_stale_temporaries(const fs::path& dir, const fs::path& lanes_dir) {
    static const std::regex lanes_tmp(R"(b[0-9]{6}\.bin\.tmp\.[0-9]+)");
    static const std::regex dir_tmp(
        R"((run\.json|road_lanes\.json|map\.geojson|map\.osm|lanes\.geojson|timings\.json|metrics\.json|report\.md|index\.html|[a-z_]+\.png)\.tmp\.[0-9]+)");
    static const std::regex viewer_tmp(R"([A-Za-z0-9_.-]+\.(js|css|png|jpg)\.tmp\.[0-9]+)");
    auto sweep = [](const fs::path& d, const std::regex& re) {
        std::error_code ec;
        for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (it->is_regular_file(ec) && std::regex_match(name, re)) fs::remove(it->path(), ec);
        }
    };
    sweep(lanes_dir, lanes_tmp);
    sweep(dir, dir_tmp);
    // The viewer's folder (viewer.h) is the run's own, tiles included: its temporaries go at every depth.
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir / "viewer", ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        std::error_code rm;
        if (it->is_regular_file(rm) && std::regex_match(name, viewer_tmp)) fs::remove(it->path(), rm);
    }
}

}  // namespace

RunLock::RunLock(const fs::path& dir, const std::string& advice) {
    const fs::path path = dir / "run.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);  // another user's lock file: lock, name nobody
    if (fd_ < 0) throw InputError(path.string() + ": cannot open the run's lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
        char host[256] = {};
        if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "unknown host");
        const std::string who = "pid " + std::to_string(::getpid()) + " on " + host + "\n";
        // Best effort: the lock is the flock; the text only names its holder in a refusal.
        const bool named = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, who.data(), who.size(), 0) == ssize_t(who.size());
        (void)named;
        return;
    }
    const int err = errno;
    if (err == EWOULDBLOCK) {
        const std::string holder = lock_holder(fd_);
        ::close(fd_);
        fd_ = -1;
        throw InputError(dir.string() + ": another sio-mapper run is using this folder (" + holder + "); " + advice);
    }
    // A file system without flock (some network mounts): the run goes on unguarded rather than not at all.
    std::fprintf(stderr, "note: %s: cannot lock (%s); two runs on this folder would not be kept apart\n", path.c_str(),
                 std::strerror(err));
    ::close(fd_);
    fd_ = -1;
}

RunLock::~RunLock() {
    if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

RunLock::RunLock(RunLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

RunLock& RunLock::operator=(RunLock&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = other.fd_;
        other.fd_ = -1;
    }
    return *this;
}

namespace {

// A run stopped by an imagery read failure resumes when only the imagery's size changed since.
bool repaired_imagery(const json& old_manifest, const json& fp) {
    if (!old_manifest.contains("imagery_read_failed")) return false;
    json a = old_manifest.value("fingerprint", json()), b = fp;
    if (!a.is_object() || !a.contains("imagery") || !a["imagery"].is_object() || !b["imagery"].is_object())
        return false;
    a["imagery"].erase("bytes");
    b["imagery"].erase("bytes");
    return a == b;
}

}  // namespace

void mark_imagery_read_failure(RunFolder& f, const std::string& message) {
    f.manifest["imagery_read_failed"] = {{"message", message}};
    write_file_atomic(f.manifest_path, f.manifest.dump(2));
}

json fingerprint_of(const RunConfig& c) {
    json fp = fingerprint(c);
    // fp16 weights change the lane images a little; the key is there only when set, so run folders made before
    // the option existed still resume.
    if (c.fp16_weights) fp["fp16_weights"] = true;
    if (!c.highway_classes.empty()) fp["highway_classes"] = c.highway_classes;  // only when set: old folders resume
    if (c.shard.active()) {
        fp["shard"] = {c.shard.index, c.shard.count};
        fp["shard_layout"] = shard_layout_name(c.shard.layout);  // shards of two layouts hold other roads
    }
    if (!c.merge_shards.empty()) {
        json from = json::array();
        for (const auto& d : c.merge_shards) from.push_back(fs::weakly_canonical(fs::absolute(d)).string());
        fp["merged_from"] = from;
    }
    return fp;
}

RunFolder open_run_folder(const RunConfig& c, const json& region_key) {
    RunFolder f;
    f.dir = c.out;
    f.lanes_dir = f.dir / "lanes";
    f.manifest_path = f.dir / "run.json";
    ensure_writable_dir(f.dir);
    f.lock = RunLock(f.dir);
    ensure_writable_dir(f.lanes_dir);
    json fp = fingerprint_of(c);
    if (!region_key.is_null()) fp["region"] = region_key;
    f.manifest = {{"tool", "sio-mapper run"}, {"fingerprint", fp}, {"stages", json::object()}};
    if (fs::exists(f.manifest_path)) {
        json old;
        try {
            old = json::parse(read_file(f.manifest_path));
        } catch (const json::exception&) {
            throw InputError(f.manifest_path.string() + ": unreadable run manifest; use an empty output folder");
        }
        // Valid JSON but not an object ([], 3, "x"): found by tests/fuzz (fuzz_run_json); value() would throw.
        if (!old.is_object())
            throw InputError(f.manifest_path.string() +
                             ": not a run manifest (not a JSON object); use an empty output folder");
        // A member of the wrong type ("imagery_read_failed": "x") would be a json::exception.
        try {
            const json old_fp = old.value("fingerprint", json());
            if (old_fp != fp && !repaired_imagery(old, fp))
                throw InputError(f.dir.string() +
                                 ": holds a run with other inputs or settings; use another --out folder");
            if (old_fp != fp) {
                std::fprintf(stderr,
                             "note: %s: resuming after the imagery failed to read (%s); its size is now %s bytes\n",
                             f.dir.c_str(), old["imagery_read_failed"].value("message", "").c_str(),
                             fp["imagery"]["bytes"].dump().c_str());
                old["fingerprint"] = fp;
                old.erase("imagery_read_failed");
            }
        } catch (const json::exception& e) {
            throw InputError(f.manifest_path.string() + ": not a run manifest of sio-mapper run (" + e.what() +
                             "); use an empty output folder");
        }
        f.manifest = old;
        remove_stale_temporaries(f.dir, f.lanes_dir);
    }
    write_file_atomic(f.manifest_path, f.manifest.dump(2));
    return f;
}

void finish_run_folder(RunFolder& f, const RunConfig& c, const RunResult& r, const std::string& lane_source,
                       const json& metrics) {
    f.manifest["stages"] = {{"lanes", "done"}, {"map", "done"}};
    f.manifest["result"] = {{"roads", r.roads},
                            {"tiles", r.tiles},
                            {"tiles_without_imagery", r.tiles_without_imagery},
                            {"lanes", r.lanes},
                            {"lane_length_m", r.lane_length_m},
                            {"lanelets", r.lanelets},
                            {"lanelet_stats",
                             {{"road_lanelets", r.lanelet_stats.road_lanelets},
                              {"junction_lanelets", r.lanelet_stats.junction_lanelets},
                              {"u_turns", r.lanelet_stats.u_turns},
                              {"data_edge_ends", r.lanelet_stats.data_edge_ends},
                              {"recentred_chains", r.lanelet_stats.recentred_chains},
                              {"virtual_boundaries", r.lanelet_stats.virtual_boundaries},
                              {"lines_unused", r.lanelet_stats.lines_unused}}},
                            {"lane_source", lane_source}};
    f.manifest["mapping"] = {{"threshold", c.threshold}, {"mapper_settings", c.mapper_settings}};
    if (c.left_hand_traffic)
        f.manifest["mapping"]["left_hand_traffic"] = true;  // only when set: shard sets stay comparable
    if (!c.lanelet_settings.empty()) f.manifest["mapping"]["lanelet_settings"] = c.lanelet_settings;
    if (!metrics.is_null()) f.manifest["metrics"] = metrics;
    write_file_atomic(f.manifest_path, f.manifest.dump(2));
}

}  // namespace pipeline
