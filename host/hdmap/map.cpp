#include "host/hdmap/map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

namespace host::hdmap {
namespace {

struct TypeRow {
    BoundaryType type;
    std::string_view name;
    std::string_view color;
    std::optional<LaneClass> cls;
};

// The type table of docs/design/hdmap.md: the only place where marking types meet lane classes.
constexpr std::array<TypeRow, 8> kTypeTable{{
    {BoundaryType::kWhiteBroken, "white_broken", "white", LaneClass::kWhiteBroken},
    {BoundaryType::kWhiteSolid, "white_solid", "white", LaneClass::kWhiteSolid},
    {BoundaryType::kYellowSolid, "yellow_solid", "yellow", LaneClass::kYellow},
    {BoundaryType::kYellowBroken, "yellow_broken", "yellow", LaneClass::kYellow},
    {BoundaryType::kDoubleYellow, "double_yellow", "yellow", LaneClass::kYellow},
    {BoundaryType::kNone, "none", "", std::nullopt},
    {BoundaryType::kCurb, "curb", "", std::nullopt},
    {BoundaryType::kUnknown, "unknown", "", std::nullopt},
}};

const TypeRow& row(BoundaryType type) {
    for (const TypeRow& r : kTypeTable) {
        if (r.type == type) return r;
    }
    return kTypeTable.back();
}

bool same_points(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, bool reversed,
                 double tol_m) {
    if (a.size() != b.size()) return false;
    const std::size_t n = a.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d& q = reversed ? b[n - 1 - i] : b[i];
        if ((a[i] - q).norm() > tol_m) return false;
    }
    return true;
}

}  // namespace

std::optional<LaneClass> lane_class(BoundaryType type) { return row(type).cls; }
std::string_view to_string(BoundaryType type) { return row(type).name; }
std::string_view color_name(BoundaryType type) { return row(type).color; }

std::optional<BoundaryType> boundary_type_from_string(std::string_view name) {
    for (const TypeRow& r : kTypeTable) {
        if (r.name == name) return r.type;
    }
    return std::nullopt;
}

double polyline_length_m(const std::vector<Eigen::Vector2d>& points) {
    double length_m = 0.0;
    for (std::size_t i = 1; i < points.size(); ++i) length_m += (points[i] - points[i - 1]).norm();
    return length_m;
}

bool clip_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                  const Eigen::Vector2d& hi, double& t0, double& t1) {
    t0 = 0.0, t1 = 1.0;
    const Eigen::Vector2d d = b - a;
    const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
    const double q[4] = {a.x() - lo.x(), hi.x() - a.x(), a.y() - lo.y(), hi.y() - a.y()};
    for (int i = 0; i < 4; ++i) {
        if (p[i] == 0.0) {
            if (q[i] < 0.0) return false;
            continue;
        }
        const double t = q[i] / p[i];
        if (p[i] < 0.0)
            t0 = std::max(t0, t);
        else
            t1 = std::min(t1, t);
        if (t0 > t1) return false;
    }
    return true;
}

double Boundary::length_m() const { return polyline_length_m(points_local); }

double Map::total_boundary_length_m() const {
    double total_m = 0.0;
    for (const Boundary& b : boundaries) total_m += b.length_m();
    return total_m;
}

void merge_duplicate_boundaries(Map& map, double tol_m) {
    // Candidates are bucketed by their unordered pair of rounded end points, so the check stays linear in
    // practice (a city map has thousands of boundaries).
    const double cell_m = std::max(tol_m, 1e-6) * 4.0;
    auto key_of = [&](const Eigen::Vector2d& p) {
        return std::pair<long long, long long>{std::llround(p.x() / cell_m), std::llround(p.y() / cell_m)};
    };
    using EndKey = std::pair<std::pair<long long, long long>, std::pair<long long, long long>>;
    std::map<EndKey, std::vector<int>> buckets;
    std::vector<int> new_index(map.boundaries.size(), -1);
    std::vector<Boundary> kept;
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        Boundary& b = map.boundaries[i];
        int match = -1;
        if (b.points_local.size() >= 2) {
            auto k0 = key_of(b.points_local.front());
            auto k1 = key_of(b.points_local.back());
            EndKey key = k0 < k1 ? EndKey{k0, k1} : EndKey{k1, k0};
            for (int j : buckets[key]) {
                const Boundary& o = kept[static_cast<std::size_t>(j)];
                if (o.type != b.type) continue;
                if (same_points(o.points_local, b.points_local, false, tol_m) ||
                    same_points(o.points_local, b.points_local, true, tol_m)) {
                    match = j;
                    break;
                }
            }
            if (match < 0) buckets[key].push_back(static_cast<int>(kept.size()));
        }
        if (match >= 0) {
            Boundary& o = kept[static_cast<std::size_t>(match)];
            o.source_id += "|" + b.source_id;
            new_index[i] = match;
        } else {
            new_index[i] = static_cast<int>(kept.size());
            kept.push_back(std::move(b));
        }
    }
    map.boundaries = std::move(kept);
    for (Lane& lane : map.lanes) {
        for (int& id : lane.left) id = new_index[static_cast<std::size_t>(id)];
        for (int& id : lane.right) id = new_index[static_cast<std::size_t>(id)];
    }
}

void reproject(Map& map, const geo::LatLon& new_origin) {
    const geo::LocalFrame from(map.crs.origin);
    const geo::LocalFrame to(new_origin);
    for (Boundary& b : map.boundaries) {
        for (Eigen::Vector2d& p : b.points_local) p = to.to_local(from.to_wgs84(p));
    }
    for (Lane& lane : map.lanes) {
        for (Eigen::Vector2d& p : lane.centerline_local) p = to.to_local(from.to_wgs84(p));
    }
    map.crs = to.crs();
}

geo::LatLon bbox_centre(const std::vector<geo::LatLon>& points) {
    if (points.empty()) return {};
    double lat0 = points.front().lat_deg, lat1 = lat0, lon0 = points.front().lon_deg, lon1 = lon0;
    for (const geo::LatLon& p : points) {
        lat0 = std::min(lat0, p.lat_deg);
        lat1 = std::max(lat1, p.lat_deg);
        lon0 = std::min(lon0, p.lon_deg);
        lon1 = std::max(lon1, p.lon_deg);
    }
    return {0.5 * (lat0 + lat1), 0.5 * (lon0 + lon1)};
}

std::vector<std::size_t> evenly_spaced_lanes(std::vector<std::size_t> lanes, int max) {
    if (max <= 0 || lanes.size() <= static_cast<std::size_t>(max)) return lanes;
    const auto k = static_cast<std::size_t>(max);
    std::vector<std::size_t> spaced;
    spaced.reserve(k);
    for (std::size_t i = 0; i < k; ++i) spaced.push_back(lanes[i * lanes.size() / k]);
    return spaced;
}

}  // namespace host::hdmap
