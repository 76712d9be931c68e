// Apollo HD map in protobuf text format (modules/map/proto/map*.proto): lanes with left/right boundary curves
// made of line segments, boundary types along s, successors, and roads whose sections list their lanes.
#include <algorithm>
#include <map>

#include "host/hdmap/detail.h"
#include "host/hdmap/io.h"
#include "host/hdmap/pbtxt.h"

namespace host::hdmap {
namespace {

// Apollo LaneBoundaryType.Type. Where an entry lists several types, a painted line wins over a curb (it is what
// the imagery shows), and yellow wins over white (the stricter line).
BoundaryType apollo_type(const std::vector<std::string>& types, bool is_virtual) {
    static const std::vector<std::pair<std::string, BoundaryType>> kPriority{
        {"DOUBLE_YELLOW", BoundaryType::kDoubleYellow}, {"SOLID_YELLOW", BoundaryType::kYellowSolid},
        {"DOTTED_YELLOW", BoundaryType::kYellowBroken}, {"SOLID_WHITE", BoundaryType::kWhiteSolid},
        {"DOTTED_WHITE", BoundaryType::kWhiteBroken},   {"CURB", BoundaryType::kCurb},
    };
    for (const auto& [name, type] : kPriority) {
        if (std::find(types.begin(), types.end(), name) != types.end()) return type;
    }
    return is_virtual ? BoundaryType::kNone : BoundaryType::kUnknown;
}

// The points of a Curve (segments of line_segment points), in projected metres.
std::vector<Eigen::Vector2d> curve_points(const pbtxt::Node& curve, const std::string& file) {
    std::vector<Eigen::Vector2d> pts;
    for (const pbtxt::Node* seg : curve.all("segment")) {
        const pbtxt::Node* line = seg->child("line_segment");
        if (line == nullptr) continue;
        for (const pbtxt::Node* p : line->all("point")) {
            Eigen::Vector2d xy(p->number("x", 0.0, file), p->number("y", 0.0, file));
            // Consecutive segments repeat their joint point.
            if (pts.empty() || (pts.back() - xy).norm() > 1e-9) pts.push_back(xy);
        }
    }
    return pts;
}

// Cuts a polyline at arc lengths cuts_m (ascending, exclusive of 0 and the end).
std::vector<std::vector<Eigen::Vector2d>> split_at(const std::vector<Eigen::Vector2d>& pts,
                                                   const std::vector<double>& cuts_m) {
    std::vector<std::vector<Eigen::Vector2d>> pieces(1);
    if (pts.empty()) return pieces;
    pieces.back().push_back(pts.front());
    std::size_t cut = 0;
    double s0_m = 0.0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
        const double len_m = (pts[i] - pts[i - 1]).norm();
        while (cut < cuts_m.size() && cuts_m[cut] < s0_m + len_m) {
            const double t = len_m > 0 ? (cuts_m[cut] - s0_m) / len_m : 0.0;
            const Eigen::Vector2d q = pts[i - 1] + t * (pts[i] - pts[i - 1]);
            pieces.back().push_back(q);
            pieces.emplace_back(1, q);
            ++cut;
        }
        pieces.back().push_back(pts[i]);
        s0_m += len_m;
    }
    return pieces;
}

}  // namespace

Map read_apollo(const std::string& path, const ReadOptions& opt) {
    detail::Problems problems(path, opt.lenient);
    const std::string text = read_text_file(path);
    const pbtxt::Node root = pbtxt::parse(text, path);

    const pbtxt::Node* header = root.child("header");
    const pbtxt::Node* projection = header ? header->child("projection") : nullptr;
    if (projection == nullptr || projection->text("proj").empty()) problems.fail("no header.projection.proj");
    detail::WgsMap wgs;
    wgs.source_crs = projection->text("proj");
    geo::TmercParams tm;
    try {
        tm = geo::parse_proj_tmerc(wgs.source_crs);
    } catch (const geo::Error& e) { problems.fail(std::string("unsupported projection: ") + e.what()); }
    auto to_wgs84 = [&](const std::vector<Eigen::Vector2d>& pts) {
        std::vector<geo::LatLon> out;
        for (const Eigen::Vector2d& p : pts) out.push_back(geo::tmerc_reverse(tm, p));
        return out;
    };

    std::map<std::string, std::string> road_of_lane;
    for (const pbtxt::Node* road : root.all("road")) {
        const pbtxt::Node* rid = road->child("id");
        const std::string road_id = rid ? rid->text("id") : std::string();
        for (const pbtxt::Node* section : road->all("section")) {
            for (const pbtxt::Node* lid : section->all("lane_id")) road_of_lane[lid->text("id")] = road_id;
        }
    }

    std::map<std::string, int> lane_index;
    std::vector<std::vector<std::string>> successor_ids;
    try {
        for (const pbtxt::Node* ln : root.all("lane")) {
            Lane lane;
            const pbtxt::Node* id = ln->child("id");
            lane.source_id = id ? id->text("id") : std::string();
            if (lane.source_id.empty()) problems.report("line " + std::to_string(ln->line) + ": lane without id");
            if (auto it = road_of_lane.find(lane.source_id); it != road_of_lane.end()) lane.road_id = it->second;
            lane.is_intersection = ln->child("junction_id") != nullptr;
            lane.kind = ln->text("type");
            if (const pbtxt::Node* cc = ln->child("central_curve"))
                wgs.centerlines.push_back(to_wgs84(curve_points(*cc, path)));
            else
                wgs.centerlines.emplace_back();
            for (const char* side : {"left_boundary", "right_boundary"}) {
                const pbtxt::Node* bnd = ln->child(side);
                const pbtxt::Node* curve = bnd ? bnd->child("curve") : nullptr;
                if (curve == nullptr) {
                    problems.report("lane " + lane.source_id + " has no " + side);
                    continue;
                }
                const bool is_virtual = bnd->text("virtual") == "true";
                // boundary_type entries start at their s; a boundary whose type changes is split there.
                std::vector<std::pair<double, BoundaryType>> runs;
                for (const pbtxt::Node* bt : bnd->all("boundary_type")) {
                    std::vector<std::string> types;
                    for (const pbtxt::Node* t : bt->all("types")) types.push_back(t->value);
                    runs.emplace_back(bt->number("s", 0.0, path), apollo_type(types, is_virtual));
                }
                if (runs.empty()) runs.emplace_back(0.0, apollo_type({}, is_virtual));
                std::stable_sort(runs.begin(), runs.end(), [](auto& a, auto& b) { return a.first < b.first; });
                std::vector<double> cuts_m;
                std::vector<BoundaryType> types{runs.front().second};
                for (std::size_t i = 1; i < runs.size(); ++i) {
                    if (runs[i].second == types.back()) continue;
                    if (runs[i].first <= 0.0) {
                        types.back() = runs[i].second;
                        continue;
                    }
                    cuts_m.push_back(runs[i].first);
                    types.push_back(runs[i].second);
                }
                const auto pieces = split_at(curve_points(*curve, path), cuts_m);
                for (std::size_t k = 0; k < pieces.size(); ++k) {
                    Boundary b;
                    b.source_id = lane.source_id + "/" + std::string(side, side[0] == 'l' ? 4 : 5) +
                                  (pieces.size() > 1 ? "/" + std::to_string(k) : "");
                    b.road_id = lane.road_id;
                    b.type = types[std::min(k, types.size() - 1)];
                    (side[0] == 'l' ? lane.left : lane.right).push_back(static_cast<int>(wgs.boundaries.size()));
                    wgs.points.push_back(to_wgs84(pieces[k]));
                    wgs.boundaries.push_back(std::move(b));
                }
            }
            std::vector<std::string> succ;
            for (const pbtxt::Node* s : ln->all("successor_id")) succ.push_back(s->text("id"));
            lane_index[lane.source_id] = static_cast<int>(wgs.lanes.size());
            successor_ids.push_back(std::move(succ));
            wgs.lanes.push_back(std::move(lane));
        }
    } catch (const geo::Error& e) { problems.fail(std::string("coordinates out of range: ") + e.what()); }
    if (wgs.lanes.empty()) problems.fail("no lane messages");
    for (std::size_t i = 0; i < wgs.lanes.size(); ++i) {
        for (const std::string& s : successor_ids[i]) {
            auto it = lane_index.find(s);
            if (it == lane_index.end())
                problems.report("lane " + wgs.lanes[i].source_id + ": unknown successor " + s);
            else
                wgs.lanes[i].successors.push_back(it->second);
        }
    }
    Map map = detail::finish(std::move(wgs), opt, problems);
    merge_duplicate_boundaries(map);
    return map;
}

}  // namespace host::hdmap
