#include "shards.h"

#include "files.h"
#include "host/hdmap/json_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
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
    if (slash == std::string::npos || !number(text.substr(0, slash), k) || !number(text.substr(slash + 1), n) ||
        n < 1 || n > 4096 || k < 1 || k > n)
        throw InputError("--shard " + text + ": expected K/N with 1 <= K <= N <= 4096 (e.g. 2/4)");
    return {k - 1, n};
}

ShardLayout parse_shard_layout(const std::string& text) {
    if (text == "hilbert") return ShardLayout::hilbert;
    if (text == "strips") return ShardLayout::strips;
    if (text == "bisect") return ShardLayout::bisect;
    throw InputError("--shard-layout " + text + ": expected bisect, hilbert or strips");
}

const char* shard_layout_name(ShardLayout layout) {
    switch (layout) {
        case ShardLayout::strips: return "strips";
        case ShardLayout::hilbert: return "hilbert";
        case ShardLayout::bisect: break;
    }
    return "bisect";
}

uint64_t hilbert_index(uint32_t x, uint32_t y, int order) {
    // The classic rotate-and-flip walk from the largest quadrant down (Hilbert 1891; Warren, Hacker's Delight 16).
    uint64_t d = 0;
    for (uint32_t s = 1u << (order - 1); s > 0; s >>= 1) {
        const uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
        d += uint64_t(s) * s * ((3 * rx) ^ ry);
        if (ry == 0) {
            if (rx == 1) {
                x = s - 1 - (x & (s - 1));
                y = s - 1 - (y & (s - 1));
            }
            std::swap(x, y);
        }
        x &= s - 1;
        y &= s - 1;
    }
    return d;
}

namespace {

struct Way {
    double length_m = 0, sum_x = 0, sum_y = 0;  // the pieces' total length and length-weighted sums of their middles
};

// The sort key of every way: west to east (strips), or the Hilbert position of its mean point in a square over
// the region (a square, so that the curve's cells are square and a shard is as wide as it is tall).
std::vector<std::pair<double, int64_t>> way_order(const std::map<int64_t, Way>& ways, ShardLayout layout) {
    double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
    for (const auto& [id, w] : ways) {
        const double x = w.sum_x / w.length_m, y = w.sum_y / w.length_m;
        min_x = std::min(min_x, x), max_x = std::max(max_x, x), min_y = std::min(min_y, y), max_y = std::max(max_y, y);
    }
    constexpr int kOrder = 16;  // 65536 cells a side: 15 cm cells over a 10 km region, ties only for twins
    const double side_m = std::max({max_x - min_x, max_y - min_y, 1e-9});
    const auto cell = [&](double v, double lo) {
        return static_cast<uint32_t>(std::clamp((v - lo) / side_m * 65535.0, 0.0, 65535.0));
    };
    std::vector<std::pair<double, int64_t>> order;  // (key, way id): ties by id
    for (const auto& [id, w] : ways) {
        const double x = w.sum_x / w.length_m, y = w.sum_y / w.length_m;
        const double key = layout == ShardLayout::strips
                               ? x
                               : static_cast<double>(hilbert_index(cell(x, min_x), cell(y, min_y), kOrder));
        order.emplace_back(key, id);
    }
    std::sort(order.begin(), order.end());
    return order;
}

struct WayPoint {
    int64_t id = 0;
    double x = 0, y = 0, length_m = 0;
};

// Recursive bisection: the ways [begin, end) cut across their wider extent where the road length splits as the
// shard counts of the two sides do (floor(count / 2) to the west or south), each side cut again, down to one
// shard. Every cut is across the longer side, so a shard stays about as wide as it is tall for any count and
// any region shape.
void bisect(std::vector<WayPoint>& w, size_t begin, size_t end, int first, int count, std::map<int64_t, int>& shard) {
    if (count == 1 || end - begin <= 1) {
        for (size_t i = begin; i < end; ++i) shard[w[i].id] = first;
        return;
    }
    double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300, total = 0;
    for (size_t i = begin; i < end; ++i) {
        min_x = std::min(min_x, w[i].x), max_x = std::max(max_x, w[i].x), min_y = std::min(min_y, w[i].y);
        max_y = std::max(max_y, w[i].y), total += w[i].length_m;
    }
    const bool across_x = max_x - min_x >= max_y - min_y;
    std::sort(w.begin() + begin, w.begin() + end, [&](const WayPoint& a, const WayPoint& b) {
        const double ka = across_x ? a.x : a.y, kb = across_x ? b.x : b.y;
        return ka != kb ? ka < kb : a.id < b.id;
    });
    const int left = count / 2;
    const double target = total * left / count;
    double before = 0;
    size_t split = begin;
    // A way goes to the first side when the middle of its length lies before the target (as strips cut).
    while (split < end && before + 0.5 * w[split].length_m <= target) before += w[split++].length_m;
    split = std::clamp(split, begin + 1, end - 1);
    bisect(w, begin, split, first, left, shard);
    bisect(w, split, end, first + left, count - left, shard);
}

}  // namespace

std::vector<int> shard_of_roads(const host::tiling::RoadNetwork& net, int count, ShardLayout layout) {
    std::map<int64_t, Way> ways;  // way id -> its pieces
    double total = 0;
    for (const auto& r : net.roads) {
        const double len = std::max(r.length_m, 1e-9);
        const Eigen::Vector2d mid = r.point_at(0.5 * r.length_m);
        auto& w = ways[r.way_id];
        w.length_m += len;
        w.sum_x += mid.x() * len;
        w.sum_y += mid.y() * len;
        total += len;
    }
    std::map<int64_t, int> shard;
    if (layout == ShardLayout::bisect) {
        std::vector<WayPoint> points;
        for (const auto& [id, w] : ways) points.push_back({id, w.sum_x / w.length_m, w.sum_y / w.length_m, w.length_m});
        bisect(points, 0, points.size(), 0, count, shard);
    } else {
        double before = 0;
        for (const auto& [key, id] : way_order(ways, layout)) {
            const double len = ways[id].length_m;
            // The way belongs to the shard that holds the middle of its length along the order's length axis.
            shard[id] = std::min(count - 1, static_cast<int>(std::floor(count * (before + 0.5 * len) / total)));
            before += len;
        }
    }
    std::vector<int> out;
    out.reserve(net.roads.size());
    for (const auto& r : net.roads) out.push_back(shard[r.way_id]);
    return out;
}

namespace {

json lane_to_json(const host::mapper::MappedLane& l) {
    json pts = json::array();
    for (const auto& p : l.points_local) pts.push_back({p.x(), p.y()});
    return {{"points_local", std::move(pts)}, {"lane_class", l.lane_class}, {"confidence", l.confidence},
            {"road_id", l.road_id},           {"road_ids", l.road_ids},     {"n_points", l.n_points}};
}

}  // namespace

json lanes_to_json(const std::vector<host::mapper::MappedLane>& lanes) {
    json a = json::array();
    for (const auto& l : lanes) a.push_back(lane_to_json(l));
    return a;
}

void write_lanes_json(const std::vector<host::mapper::MappedLane>& lanes, std::ostream& out) {
    host::hdmap::JsonWriter a(out, -1, 0, false);
    for (const auto& l : lanes) {
        a.item();
        a.value(lane_to_json(l));
    }
    a.close();
}

namespace {

// An integer, refused when it is a float or out of T's range: nlohmann's get<T> casts a float such as 1e53 to an
// integer, which is undefined behaviour (found by tests/fuzz, fuzz_road_lanes, UBSan).
template <class T>
T integer(const json& v, const std::string& what, const std::string& where) {
    bool fits = false;
    if (v.is_number_unsigned()) {
        fits = v.get<uint64_t>() <= uint64_t(std::numeric_limits<T>::max());
    } else if (v.is_number_integer()) {
        const int64_t x = v.get<int64_t>();
        fits = x >= int64_t(std::numeric_limits<T>::min()) &&
               (x < 0 || uint64_t(x) <= uint64_t(std::numeric_limits<T>::max()));
    }
    if (!fits) throw InputError(where + ": " + what + " is " + v.dump() + ", not an integer in range");
    return v.is_number_unsigned() ? static_cast<T>(v.get<uint64_t>()) : static_cast<T>(v.get<int64_t>());
}

}  // namespace

std::vector<host::mapper::MappedLane> lanes_from_json(const json& j, const std::string& where) {
    std::vector<host::mapper::MappedLane> lanes;
    try {
        for (const auto& e : j) {
            host::mapper::MappedLane l;
            for (const auto& p : e.at("points_local"))
                l.points_local.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
            l.lane_class = integer<int>(e.at("lane_class"), "lane_class", where);
            // The class indexes the mapper's per-class tables (fusion's votes).
            if (l.lane_class < 0 || l.lane_class >= host::mapper::kLaneClasses)
                throw InputError(where + ": lane_class " + std::to_string(l.lane_class) + " is not 0.." +
                                 std::to_string(host::mapper::kLaneClasses - 1));
            l.confidence = e.at("confidence").get<double>();
            l.road_id = integer<int64_t>(e.at("road_id"), "road_id", where);
            if (!e.at("road_ids").is_array()) throw InputError(where + ": road_ids is not a list");
            for (const auto& r : e.at("road_ids")) l.road_ids.push_back(integer<int64_t>(r, "a road id", where));
            l.n_points = integer<size_t>(e.at("n_points"), "n_points", where);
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
        } catch (const json::exception&) { throw InputError(manifest_path.string() + ": unreadable run manifest"); }
        // A member of the wrong type ("stages": [], "shard": "x") is a json::exception: found by tests/fuzz
        // (fuzz_run_json). The InputErrors thrown inside pass through.
        try {
            json fp = m.value("fingerprint", json());
            if (!fp.is_object() || !fp.contains("shard"))
                throw InputError(d + ": not a shard run (it was run without --shard K/N)");
            const int k = fp["shard"].at(0).get<int>(), n = fp["shard"].at(1).get<int>();
            if (n < 1 || k < 0 || k >= n)
                throw InputError(manifest_path.string() + ": shard " + std::to_string(int64_t(k) + 1) + "/" +
                                 std::to_string(n) + " is not a shard (corrupt run manifest?)");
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
            } else if (fp.value("shard_layout", "strips") != set.fingerprint.value("shard_layout", "strips")) {
                throw InputError(d + ": cut with --shard-layout " + fp.value("shard_layout", "strips") + ", " +
                                 dirs.front() + " with " + set.fingerprint.value("shard_layout", "strips") +
                                 "; run every shard with one layout");
            } else if (fp != set.fingerprint || n != count) {
                throw InputError(d + ": a shard of another run (inputs or settings differ from " + dirs.front() + ")");
            } else if (mapping != set.mapping) {
                throw InputError(d + ": mapped with other --threshold / --mapper settings than " + dirs.front() +
                                 "; run the shards with the same settings");
            }
            for (const auto& [k2, p] : found)
                if (k2 == k)
                    throw InputError(d + ": shard " + std::to_string(k + 1) + "/" + std::to_string(n) +
                                     " given twice (also " + p.string() + ")");
            found.emplace_back(k, dir);
            const json r = m.value("result", json::object());
            set.tiles += r.value("tiles", size_t(0));
            set.tiles_without_imagery += r.value("tiles_without_imagery", size_t(0));
        } catch (const json::exception& e) {
            throw InputError(manifest_path.string() + ": not a run manifest of sio-mapper run (" + e.what() + ")");
        }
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
