#include "shards.h"

#include "files.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numeric>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

ShardSpec parse_shard(const std::string& text) {
    const size_t slash = text.find('/');
    int k = 0, n = 0;
    const auto number = [](const std::string& s, int& v) {
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        return ec == std::errc() && end == s.data() + s.size();
    };
    if (slash == std::string::npos || !number(text.substr(0, slash), k) || !number(text.substr(slash + 1), n) || n < 1 ||
        n > 4096 || k < 1 || k > n)
        throw InputError("--shard " + text + ": expected K/N with 1 <= K <= N <= 4096 (e.g. 2/4)");
    return {k - 1, n};
}

std::vector<int> shard_of_roads(const host::tiling::RoadNetwork& net, int count) {
    // One entry per OSM way: its pieces' total length and length-weighted mean x.
    std::map<int64_t, std::pair<double, double>> ways;  // way id -> (length, sum of x * length)
    for (const auto& r : net.roads) {
        const double len = std::max(r.length_m, 1e-9);
        auto& w = ways[r.way_id];
        w.first += len;
        w.second += r.point_at(0.5 * r.length_m).x() * len;
    }
    std::vector<std::pair<double, int64_t>> order;  // (mean x, way id): west to east, ties by id
    double total = 0;
    for (const auto& [id, w] : ways) {
        order.emplace_back(w.second / w.first, id);
        total += w.first;
    }
    std::sort(order.begin(), order.end());
    std::map<int64_t, int> shard;
    double before = 0;
    for (const auto& [x, id] : order) {
        const double len = ways[id].first;
        // The way belongs to the shard that holds the middle of its length on the west-to-east length axis.
        shard[id] = std::min(count - 1, static_cast<int>(std::floor(count * (before + 0.5 * len) / total)));
        before += len;
    }
    std::vector<int> out;
    out.reserve(net.roads.size());
    for (const auto& r : net.roads) out.push_back(shard[r.way_id]);
    return out;
}

json lanes_to_json(const std::vector<host::mapper::MappedLane>& lanes) {
    json a = json::array();
    for (const auto& l : lanes) {
        json pts = json::array();
        for (const auto& p : l.points_local) pts.push_back({p.x(), p.y()});
        a.push_back({{"points_local", pts}, {"lane_class", l.lane_class}, {"confidence", l.confidence},
                     {"road_id", l.road_id}, {"road_ids", l.road_ids}, {"n_points", l.n_points}});
    }
    return a;
}

std::vector<host::mapper::MappedLane> lanes_from_json(const json& j, const std::string& where) {
    std::vector<host::mapper::MappedLane> lanes;
    try {
        for (const auto& e : j) {
            host::mapper::MappedLane l;
            for (const auto& p : e.at("points_local")) l.points_local.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
            l.lane_class = e.at("lane_class").get<int>();
            l.confidence = e.at("confidence").get<double>();
            l.road_id = e.at("road_id").get<int64_t>();
            l.road_ids = e.at("road_ids").get<std::vector<int64_t>>();
            l.n_points = e.at("n_points").get<size_t>();
            lanes.push_back(std::move(l));
        }
    } catch (const json::exception& e) {
        throw InputError(where + ": not a lane list written by sio-mapper run (" + e.what() + ")");
    }
    return lanes;
}

ShardSet read_shard_set(const std::vector<std::string>& dirs) {
    if (dirs.empty()) throw InputError("merge: no shard folders given");
    ShardSet set;
    std::vector<std::pair<int, fs::path>> found;
    int count = 0;
    for (const std::string& d : dirs) {
        const fs::path dir(d), manifest_path = dir / "run.json";
        if (!fs::exists(manifest_path)) throw InputError(d + ": no run.json: not a sio-mapper run folder");
        json m;
        try {
            m = json::parse(read_file(manifest_path));
        } catch (const json::exception&) {
            throw InputError(manifest_path.string() + ": unreadable run manifest");
        }
        json fp = m.value("fingerprint", json());
        if (!fp.is_object() || !fp.contains("shard"))
            throw InputError(d + ": not a shard run (it was run without --shard K/N)");
        const int k = fp["shard"].at(0).get<int>(), n = fp["shard"].at(1).get<int>();
        if (m.value("stages", json::object()).value("map", "") != "done" || !fs::exists(dir / "road_lanes.json"))
            throw InputError(d + ": shard " + std::to_string(k + 1) + "/" + std::to_string(n) +
                             " has not finished: run it again to resume, then merge");
        fp.erase("shard");
        const json mapping = m.value("mapping", json());
        if (found.empty()) {
            set.fingerprint = fp;
            set.mapping = mapping;
            set.lane_source = m.value("result", json::object()).value("lane_source", "");
            count = n;
        } else if (fp != set.fingerprint || n != count) {
            throw InputError(d + ": a shard of another run (inputs or settings differ from " + dirs.front() + ")");
        } else if (mapping != set.mapping) {
            throw InputError(d + ": mapped with other --threshold / --mapper settings than " + dirs.front() +
                             "; run the shards with the same settings");
        }
        for (const auto& [k2, p] : found)
            if (k2 == k) throw InputError(d + ": shard " + std::to_string(k + 1) + "/" + std::to_string(n) + " given twice (also " + p.string() + ")");
        found.emplace_back(k, dir);
        const json r = m.value("result", json::object());
        set.tiles += r.value("tiles", size_t(0));
        set.tiles_without_imagery += r.value("tiles_without_imagery", size_t(0));
    }
    if (static_cast<int>(found.size()) != count) {
        std::string missing;
        for (int k = 0; k < count; ++k)
            if (std::none_of(found.begin(), found.end(), [&](const auto& f) { return f.first == k; }))
                missing += (missing.empty() ? "" : ", ") + std::to_string(k + 1) + "/" + std::to_string(count);
        throw InputError("merge: shard(s) " + missing + " missing; give every shard folder of the run");
    }
    std::sort(found.begin(), found.end());
    for (const auto& f : found) set.dirs.push_back(f.second);
    return set;
}

}  // namespace pipeline
