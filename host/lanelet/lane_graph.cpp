// The lane graph: centre lines, reachability and its GeoJSON.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/hdmap/json_writer.h"
#include "host/hdmap/reach.h"
#include "host/lanelet/detail.h"

namespace host::lanelet {
namespace {

using detail::Polyline;

Polyline side_points(const hdmap::Map& map, const std::vector<int>& side) {
    Polyline pts;
    for (int b : side) {
        if (b < 0 || static_cast<std::size_t>(b) >= map.boundaries.size()) continue;
        const auto& p = map.boundaries[static_cast<std::size_t>(b)].points_local;
        pts.insert(pts.end(), p.begin(), p.end());
    }
    return detail::dedupe(pts);
}

// Lanelet2's signedDistance sign: positive where p lies left of the line (at its closest segment).
double side_of(const Polyline& line, const Eigen::Vector2d& p) {
    double best = 1e300, sign = 0;
    for (std::size_t i = 1; i < line.size(); ++i) {
        const Eigen::Vector2d e = line[i] - line[i - 1];
        const double len2 = e.squaredNorm();
        const double t = len2 > 0 ? std::clamp((p - line[i - 1]).dot(e) / len2, 0.0, 1.0) : 0.0;
        const double d = (line[i - 1] + t * e - p).squaredNorm();
        if (d < best) best = d, sign = detail::cross(e, p - line[i - 1]);
    }
    return sign;
}

Eigen::Vector2d middle(const Polyline& l) { return l.size() > 2 ? l[l.size() / 2] : 0.5 * (l.front() + l.back()); }

double round9(double v) { return std::round(v * 1e9) / 1e9; }

}  // namespace

std::vector<Eigen::Vector2d> lane_centerline(const hdmap::Map& map, const hdmap::Lane& lane) {
    if (lane.centerline_local.size() >= 2) return lane.centerline_local;
    Polyline left = side_points(map, lane.left), right = side_points(map, lane.right);
    if (left.size() < 2 || right.size() < 2) return {};
    // geometry::align of lanelet2_core: the left side is turned until the right one lies on its right, then the
    // right side until the left one lies on its left.
    if (!(side_of(left, middle(right)) < 0)) std::reverse(left.begin(), left.end());
    if (!(side_of(right, middle(left)) > 0)) std::reverse(right.begin(), right.end());
    return detail::midline(left, right, static_cast<int>(std::max({left.size(), right.size(), std::size_t{2}})));
}

std::vector<bool> reachable(const hdmap::Map& map, int from) {
    // One seed set of hdmap::reach_masks (the routing checks' 64-source pass), bit 0.
    std::vector<uint64_t> masks;
    hdmap::reach_masks(hdmap::lane_digraph(map), std::vector<std::vector<int32_t>>{{from}},
                       hdmap::SeedMode::kSeedsReached, masks);
    std::vector<bool> seen(masks.size());
    for (std::size_t l = 0; l < masks.size(); ++l) seen[l] = (masks[l] & 1) != 0;
    return seen;
}

void write_lane_graph_geojson(const hdmap::Map& map, std::ostream& out) {
    const geo::LocalFrame frame = map.frame();
    std::vector<std::vector<int>> preds(map.lanes.size());
    for (std::size_t l = 0; l < map.lanes.size(); ++l)
        for (int s : map.lanes[l].successors)
            if (s >= 0 && static_cast<std::size_t>(s) < map.lanes.size())
                preds[static_cast<std::size_t>(s)].push_back(static_cast<int>(l));
    auto side_type = [&](const std::vector<int>& side) {
        return side.size() == 1 ? hdmap::to_string(map.boundaries[static_cast<std::size_t>(side[0])].type)
                                : std::string_view("unknown");
    };
    auto broken = [&](const std::vector<int>& side) {
        if (side.size() != 1) return false;
        const auto t = map.boundaries[static_cast<std::size_t>(side[0])].type;
        return t == hdmap::BoundaryType::kWhiteBroken || t == hdmap::BoundaryType::kYellowBroken;
    };
    // {"features", "sio:origin", "type"} compact, in nlohmann's key order, one feature at a time.
    hdmap::JsonWriter doc(out, -1, 0, true);
    doc.key("features");
    hdmap::JsonWriter features = doc.open_child(false);
    for (std::size_t l = 0; l < map.lanes.size(); ++l) {
        const hdmap::Lane& lane = map.lanes[l];
        nlohmann::json coords = nlohmann::json::array();
        for (const Eigen::Vector2d& p : lane_centerline(map, lane)) {
            const geo::LatLon ll = frame.to_wgs84(p);
            coords.push_back({round9(ll.lon_deg), round9(ll.lat_deg)});
        }
        if (coords.size() < 2) continue;
        features.item();
        features.value({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", std::move(coords)}}},
                        {"properties",
                         {{"id", l},
                          {"source_id", lane.source_id},
                          {"road_id", lane.road_id},
                          {"successors", lane.successors},
                          {"predecessors", preds[l]},
                          {"is_intersection", lane.is_intersection},
                          {"left_type", side_type(lane.left)},
                          {"right_type", side_type(lane.right)},
                          {"lane_change_left", broken(lane.left)},
                          {"lane_change_right", broken(lane.right)}}}});
    }
    features.close();
    doc.key("sio:origin");
    doc.value({{"lat_deg", map.crs.origin.lat_deg}, {"lon_deg", map.crs.origin.lon_deg}});
    doc.key("type");
    doc.value("FeatureCollection");
    doc.close();
}

std::string lane_graph_geojson(const hdmap::Map& map) {
    std::ostringstream out;
    write_lane_graph_geojson(map, out);
    return out.str();
}

}  // namespace host::lanelet
