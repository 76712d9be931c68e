// run.json as a resumed run (open_run_folder) and a merge (read_shard_set, merge_config) read it: whatever the
// file holds, an InputError naming it, never another exception (exit 1). The cases are what tests/fuzz/fuzz_run_json
// found (issue 28) and their neighbours.
#include "tools/pipeline/config.h"
#include "tools/pipeline/files.h"
#include "tools/pipeline/run_folder.h"
#include "tools/pipeline/shards.h"

#include "temp_dir.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace {
using namespace pipeline;
using nlohmann::json;
using pipeline_test::TempDir;

// A finished shard 1/1 of a run with every input empty: what fingerprint_of gives for RunConfig{} with shard 1/1.
json finished_shard() {
    return json::parse(R"({"tool": "sio-mapper run",
        "fingerprint": {"osm": null, "imagery": null, "imagery_crs": "EPSG:4326", "aerial_lanes": false, "bbox": null,
                        "weights": null, "ground_truth": null, "oracle": false, "batch": 8, "stride_m": 8.0,
                        "north_up": false, "shard": [0, 1]},
        "stages": {"lanes": "done", "map": "done"},
        "result": {"roads": 1, "tiles": 3, "tiles_without_imagery": 0, "lanes": 2, "lane_length_m": 10.0,
                   "lanelets": 1, "lane_source": "network"},
        "mapping": {"threshold": 0.5, "mapper_settings": []}})");
}

// Runs f, expects an InputError whose one-line message contains every needle.
template <class F>
void expect_input_error(F&& f, std::initializer_list<std::string> needles) {
    try {
        f();
        ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
    }
}

TEST(RunManifest, ValidJsonThatIsNotAnObjectIsRefused) {
    const TempDir tmp;
    RunConfig c;
    c.out = tmp.path().string();
    for (const char* text : {"[]", "[1, 2]", "3", "\"run\"", "null"}) {
        SCOPED_TRACE(text);
        const std::string manifest = tmp.write("run.json", text).string();
        expect_input_error([&] { (void)open_run_folder(c); }, {manifest, "not a run manifest"});
    }
}

// A run whose imagery failed mid-read resumes once the file is whole; a mark of the wrong type is an InputError.
TEST(RunManifest, ImageryFailureMarkOfTheWrongTypeIsRefused) {
    const TempDir tmp;
    RunConfig c;
    c.out = (tmp.path() / "run").string();
    c.imagery = tmp.write("ortho.tif", "not yet whole").string();
    json m = {{"tool", "sio-mapper run"}, {"fingerprint", fingerprint_of(c)}, {"stages", json::object()}};
    m["fingerprint"]["imagery"]["bytes"] = 3;  // the size when the read failed
    m["imagery_read_failed"] = "x";
    std::filesystem::create_directories(c.out);
    const std::string manifest = (std::filesystem::path(c.out) / "run.json").string();
    std::ofstream(manifest) << m.dump();
    expect_input_error([&] { (void)open_run_folder(c); }, {manifest, "not a run manifest"});
}

TEST(RunManifest, ShardManifestOfTheWrongShapeIsAnInputError) {
    const TempDir tmp;
    tmp.write("road_lanes.json", "[]");
    const std::vector<std::string> dirs{tmp.path().string()};
    const std::string manifest = (tmp.path() / "run.json").string();
    tmp.write("run.json", finished_shard().dump());
    const RunConfig merged = merge_config(read_shard_set(dirs), dirs, (tmp.path() / "out").string());
    EXPECT_EQ(merged.batch, 8u);  // the untouched manifest is read

    auto edited = [&](const std::function<void(json&)>& edit) {
        json m = finished_shard();
        edit(m);
        tmp.write("run.json", m.dump());
    };
    const std::vector<std::function<void(json&)>> shard_set_errors = {
        [](json& m) { m["stages"] = json::array(); },
        [](json& m) { m["fingerprint"]["shard"] = "1/1"; },
        [](json& m) { m["fingerprint"]["shard"] = {0}; },
        [](json& m) { m["fingerprint"]["shard"] = {0.5, "x"}; },
        [](json& m) { m["fingerprint"]["shard"] = {5, 2}; },
        [](json& m) { m["fingerprint"]["shard"] = {2147483647, 1}; },
        [](json& m) { m["fingerprint"]["shard"] = {-1, 1}; },
        [](json& m) { m["result"] = 3; },
        [](json& m) { m["result"]["tiles"] = "three"; },
    };
    for (size_t i = 0; i < shard_set_errors.size(); ++i) {
        SCOPED_TRACE(i);
        edited(shard_set_errors[i]);
        expect_input_error([&] { (void)read_shard_set(dirs); }, {manifest});
    }
    const std::vector<std::function<void(json&)>> config_errors = {
        [](json& m) { m["mapping"] = json::array(); },
        [](json& m) { m["mapping"]["threshold"] = "high"; },
        [](json& m) { m["fingerprint"]["batch"] = "8"; },
        [](json& m) {
            m["fingerprint"]["bbox"] = {1, 2};
        },
        [](json& m) {
            m["fingerprint"]["osm"] = {{"path", 7}};
        },
    };
    for (size_t i = 0; i < config_errors.size(); ++i) {
        SCOPED_TRACE(i);
        edited(config_errors[i]);
        expect_input_error([&] { (void)merge_config(read_shard_set(dirs), dirs, (tmp.path() / "out").string()); },
                           {manifest, "wrong type"});
    }
}

}  // namespace

// A streamed output (map.osm, the GeoJSON files) whose writer fails midway leaves the previous file as it was
// and no temporary file beside it; a writer that finishes replaces it whole.
TEST(WriteFileAtomic, AWriterThatThrowsLeavesTheOldFileAndNoTemporary) {
    TempDir dir;
    const std::filesystem::path p = dir.path() / "map.osm";
    write_file_atomic(p, std::string("old"));
    EXPECT_THROW(write_file_atomic(p,
                                   [](std::ostream& out) {
                                       out << "half a file";
                                       throw std::runtime_error("the writer failed");
                                   }),
                 std::runtime_error);
    EXPECT_EQ(pipeline_test::slurp(p), "old");
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) EXPECT_EQ(e.path().filename(), "map.osm");
    write_file_atomic(p, [](std::ostream& out) { out << "new" << ' ' << 42; });
    EXPECT_EQ(pipeline_test::slurp(p), "new 42");
}
