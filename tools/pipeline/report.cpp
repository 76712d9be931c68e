#include "report.h"

#include "files.h"
#include "host/eval/map_metrics.h"
#include "host/eval/report.h"
#include "host/lanelet/lanelet.h"
#include "host/lanelet/score.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const cv::Scalar kNoImagery(40, 40, 40);

cv::Scalar class_colour(host::hdmap::BoundaryType t) {
    using B = host::hdmap::BoundaryType;
    switch (t) {
        case B::kWhiteBroken: return {255, 120, 255};  // RGB: magenta-white, distinct from solid white
        case B::kWhiteSolid: return {255, 255, 255};
        default: return {255, 210, 0};
    }
}

// The map (and the ground truth, thin and cyan) over the imagery, at most ~2000 px on a side.
void overview(const fs::path& path, const ReportInputs& in) {
    Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    auto grow = [&](const host::hdmap::Map& m) {
        for (const auto& b : m.boundaries)
            for (const auto& p : b.points_local) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    };
    grow(*in.map);
    if (in.ground_truth) grow(*in.ground_truth);
    if (lo.x() > hi.x()) return;
    lo -= Eigen::Vector2d(20, 20);
    hi += Eigen::Vector2d(20, 20);
    const double gsd = std::max(0.25, std::max(hi.x() - lo.x(), hi.y() - lo.y()) / 2000.0);
    const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / gsd)),
              h = static_cast<int>(std::ceil((hi.y() - lo.y()) / gsd));
    cv::Mat img(h, w, CV_8UC3, kNoImagery);
    if (in.imagery) {
        const host::geo::LocalFrame frame(in.map->crs.origin);
        auto r =
            read_imagery_rgb(*in.imagery, host::imagery::OutputGrid::local_rect(frame, {lo.x(), hi.y()}, gsd, w, h));
        if (r) img = *r;
    }
    auto px = [&](const Eigen::Vector2d& p) {
        return cv::Point(static_cast<int>((p.x() - lo.x()) / gsd * 16), static_cast<int>((hi.y() - p.y()) / gsd * 16));
    };
    auto draw = [&](const host::hdmap::Map& m, bool gt) {
        for (const auto& b : m.boundaries) {
            if (!b.lane_class()) continue;
            std::vector<cv::Point> pts;
            for (const auto& p : b.points_local) pts.push_back(px(p));
            cv::polylines(img, pts, false, gt ? cv::Scalar(0, 220, 255) : class_colour(b.type), gt ? 1 : 2, cv::LINE_AA,
                          4);
        }
    };
    if (in.ground_truth) draw(*in.ground_truth, true);
    draw(*in.map, false);
    write_image_atomic(path, img);
}

// A_m(theta) for theta in 0.05 .. 2 m, drawn as a curve with axes (the paper's accuracy-vs-threshold figure).
json accuracy_curve(const fs::path& path, const host::eval::EdgeMatching& matching) {
    json pts = json::array();
    const int W = 640, H = 400, L = 60, B = 50, T = 20, R = 20;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::rectangle(img, {L, T}, {W - R, H - B}, {0, 0, 0}, 1);
    std::vector<cv::Point> curve;
    for (int i = 1; i <= 40; ++i) {
        const double theta = 0.05 * i;
        const double a = host::eval::map_accuracy_pct(matching, theta);
        pts.push_back({{"theta_m", theta}, {"accuracy_pct", std::isnan(a) ? json(nullptr) : json(a)}});
        if (!std::isnan(a))
            curve.emplace_back(L + static_cast<int>((W - L - R) * theta / 2.0),
                               H - B - static_cast<int>((H - T - B) * a / 100.0));
    }
    for (int g = 0; g <= 4; ++g) {
        const int y = H - B - (H - T - B) * g / 4;
        cv::line(img, {L, y}, {W - R, y}, {225, 225, 225}, 1);
        cv::putText(img, std::to_string(25 * g), {L - 35, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
                    cv::LINE_AA);
        const int x = L + (W - L - R) * g / 4;
        std::ostringstream os;
        os << 0.5 * g;
        cv::putText(img, os.str(), {x - 10, H - B + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    }
    cv::polylines(img, curve, false, {200, 40, 40}, 2, cv::LINE_AA);
    cv::putText(img, "threshold theta (m)", {W / 2 - 80, H - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
                cv::LINE_AA);
    cv::putText(img, "A_m(theta) %", {5, 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    write_image_atomic(path, img);
    return pts;
}

// The lanelets against the truth's lanes (host::lanelet::score_lanelets): true lanes matched by a lanelet centre
// line, true successor pairs reproduced, true routes the lanelets also have.
json lanelet_score(const host::hdmap::Map& truth, const host::hdmap::Map& lanelets, std::string& md) {
    const host::lanelet::Score sc = host::lanelet::score_lanelets(truth, lanelets);
    const auto share = [](double v) { return std::round(v * 1000.0) / 10.0; };
    std::ostringstream os;
    os << "\n### Lanelets against the true lanes\n\n| | |\n|---|---|\n";
    os << "| true lanes matched by a lanelet | " << sc.matched_lanes << " / " << sc.true_lanes << " ("
       << share(sc.lane_share()) << " %) |\n";
    os << "| true successor pairs reproduced | " << sc.pairs_found << " / " << sc.true_pairs << " ("
       << share(sc.pair_share()) << " %) |\n";
    os << "| true routes also routable | " << sc.routes_found << " / " << sc.routes << " (" << share(sc.route_share())
       << " %" << (sc.route_sources < sc.true_lanes ? ", from " + std::to_string(sc.route_sources) + " lanes" : "")
       << ") |\n";
    os << "| lanelets on a true lane | " << sc.built_matched << " / " << sc.built_lanes << " ("
       << share(sc.built_share()) << " %) |\n";
    // Which true lanes no lanelet matches, and which true successor pairs no lanelet route reproduces, by the
    // truth's own ids and where they are: what a user looks at next.
    const host::geo::LocalFrame frame = truth.frame();
    const auto where = [&](const host::hdmap::Lane& lane, bool at_end, json& entry) {
        const std::vector<Eigen::Vector2d> c = host::lanelet::lane_centerline(truth, lane);
        if (c.empty()) return std::string();
        const host::geo::LatLon p = frame.to_wgs84(at_end ? c.back() : c[c.size() / 2]);
        entry["lat_deg"] = p.lat_deg, entry["lon_deg"] = p.lon_deg;
        std::ostringstream w;
        w.precision(7);
        w << std::fixed << " (" << p.lat_deg << ", " << p.lon_deg << ")";
        return w.str();
    };
    constexpr std::size_t kListed = 12;
    const auto heading = [&](std::size_t n, const char* what, const char* note) {
        os << "\n"
           << what << " (" << n << (n > kListed ? ", the first " + std::to_string(kListed) : std::string()) << "; "
           << note << "):";
    };
    json unmatched = json::array();
    if (!sc.unmatched.empty()) {
        heading(sc.unmatched.size(), "True lanes without a lanelet", "the truth's id at the middle of its centre line");
        for (std::size_t i = 0; i < sc.unmatched.size(); ++i) {
            const host::hdmap::Lane& lane = truth.lanes[static_cast<std::size_t>(sc.unmatched[i])];
            json entry = {{"source_id", lane.source_id}};
            const std::string at = where(lane, false, entry);
            if (i < kListed) os << (i ? ", " : " ") << "`" << lane.source_id << "`" << at;
            unmatched.push_back(std::move(entry));
        }
        os << ".\n";
    }
    json missing = json::array();
    if (!sc.missing_pairs.empty()) {
        heading(sc.missing_pairs.size(), "True successor pairs no lanelet route reproduces", "where the first ends");
        for (std::size_t i = 0; i < sc.missing_pairs.size(); ++i) {
            const host::hdmap::Lane& a = truth.lanes[static_cast<std::size_t>(sc.missing_pairs[i].first)];
            const host::hdmap::Lane& b = truth.lanes[static_cast<std::size_t>(sc.missing_pairs[i].second)];
            json entry = {{"from_source_id", a.source_id}, {"to_source_id", b.source_id}};
            const std::string at = where(a, true, entry);
            if (i < kListed) os << (i ? ", " : " ") << "`" << a.source_id << "` -> `" << b.source_id << "`" << at;
            missing.push_back(std::move(entry));
        }
        os << ".\n";
    }
    md += os.str();
    return {{"true_lanes", sc.true_lanes},
            {"matched_lanes", sc.matched_lanes},
            {"true_pairs", sc.true_pairs},
            {"pairs_found", sc.pairs_found},
            {"routes", sc.routes},
            {"routes_found", sc.routes_found},
            {"route_sources", sc.route_sources},
            {"built_lanes", sc.built_lanes},
            {"built_matched", sc.built_matched},
            {"unmatched_true_lanes", std::move(unmatched)},
            {"missing_successor_pairs", std::move(missing)}};
}

// Which roads were mapped and which not (and why), and where the lane count behind the road mask was guessed.
void roads_section(std::ostringstream& md, const RoadAccount& a) {
    md << "## Roads\n\n" << a.ways_used << " ways mapped.\n\n";
    if (!a.skipped.empty()) {
        md << "| not mapped | ways |\n|---|---|\n";
        for (const auto& [why, n] : a.skipped) md << "| " << why << " | " << n << " |\n";
        md << "\n";
    }
    if (!a.lanes_from_class.empty()) {
        size_t total = 0;
        for (const auto& [cls, n] : a.lanes_from_class) total += n;
        md << total
           << " mapped road pieces have no `lanes` tag; their width (the road mask) comes from the highway "
              "class: ";
        bool first = true;
        for (const auto& [cls, n] : a.lanes_from_class) md << (first ? "" : ", ") << cls << " " << n, first = false;
        md << ".\n\n";
    }
}

}  // namespace

std::optional<cv::Mat> read_imagery_rgb(host::imagery::ImagerySource& imagery, const host::imagery::OutputGrid& grid) {
    auto r = imagery.read_partial(grid);
    if (!r.image) return std::nullopt;
    if (!r.valid.empty()) r.image->setTo(kNoImagery, r.valid == 0);
    return std::move(*r.image);
}

void write_image_atomic(const fs::path& path, const cv::Mat& rgb) {
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<uint8_t> bytes;
    const std::string ext = path.extension().string();
    const std::vector<int> params = ext == ".jpg" ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 80} : std::vector<int>{};
    cv::imencode(ext, bgr, bytes, params);
    write_file_atomic(path, bytes.data(), bytes.size());
}

Scores score_run(const std::string& out_dir, const ReportInputs& in) {
    Scores out;
    if (!in.ground_truth) return out;
    const fs::path dir(out_dir);
    const host::eval::EvalOptions eo;
    host::eval::validate(eo);
    const auto cons = host::eval::lane_polylines(*in.map), gt = host::eval::lane_polylines(*in.ground_truth);
    // One edge matching serves the map metrics, the accuracy curve and the viewer (evaluate_maps would make its own).
    host::eval::EdgeMatching matching = host::eval::match_edges(cons, gt, eo);
    host::eval::Report report;
    report.options = eo;
    report.map = host::eval::map_metrics(matching, eo.accuracy_thresholds_m);
    report.chamfer = host::eval::chamfer_scores(cons, gt, eo.chamfer_thresholds_m, eo.chamfer_step_m);
    // The lines are scored as lines; the lanelets' centre lines against the truth's lanes (GEO/TOPO, routes).
    const bool lanes = in.lanelets && !in.lanelets->lanes.empty() && !in.ground_truth->lanes.empty();
    if (lanes)
        report.lane_graph = host::eval::lane_graph_metrics(*in.lanelets, *in.ground_truth, report.lane_graph_options);
    out.metrics = host::eval::to_json(report);
    out.metrics["accuracy_curve"] = accuracy_curve(dir / "am_curve.png", matching);
    if (in.matching) *in.matching = std::move(matching);
    out.markdown = host::eval::to_markdown(report);
    if (lanes) out.metrics["lanelets"] = lanelet_score(*in.ground_truth, *in.lanelets, out.markdown);
    write_file_atomic(dir / "metrics.json", out.metrics.dump(2));
    return out;
}

void write_report(const std::string& out_dir, const ReportInputs& in, const Scores& scores) {
    const fs::path out(out_dir);
    const RunConfig& c = *in.config;
    const RunResult& r = *in.result;
    const std::string& metrics_md = scores.markdown;
    overview(out / "overview.png", in);

    std::ostringstream md;
    md << "# sio-mapper run\n\n![map over the imagery](overview.png)\n\n";
    md << "Lane lines: white solid in white, white broken in pink, yellow in yellow";
    if (in.ground_truth) md << "; the ground truth thin in cyan";
    md << ".\n\n## Result\n\n| | |\n|---|---|\n";
    md << "| roads | " << r.roads << " |\n| tiles | " << r.tiles << " (" << r.tiles_without_imagery
       << " without imagery) |\n";
    md << "| lane lines | " << r.lanes << " (" << std::round(r.lane_length_m) << " m) |\n";
    const host::lanelet::LaneletStats& ls = r.lanelet_stats;
    md << "| lanelets | " << r.lanelets << " (map.osm, lane graph in lanes.geojson): " << ls.road_lanelets
       << " on roads, " << ls.junction_lanelets << " in junctions (" << ls.u_turns
       << " U-turns at dead ends); road ends where the data stops (no U-turn): " << ls.data_edge_ends
       << "; lines that bound no lanelet: " << ls.lines_unused;
    if (ls.recentred_chains > 0) md << "; roads moved onto their paint: " << ls.recentred_chains;
    md << " |\n";
    md << "| lane images | " << in.lane_source << " |\n\n";
    if (in.roads) roads_section(md, *in.roads);
    if (in.ground_truth) {
        md << "## Metrics against the ground truth\n\nDefinitions: docs/METRICS.md of sio-mapper.\n\n" << metrics_md;
        md << "\n![A_m versus threshold](am_curve.png)\n\n";
    } else if (!c.ground_truth.empty() && c.shard.active()) {
        md << "## Metrics\n\nA shard is scored in the merge (`sio-mapper merge`): the ground truth covers the whole "
              "region.\n\n";
    }
    md << "## Stages\n\n| stage | seconds | items | items/s |\n|---|---|---|---|\n";
    for (const auto& s : r.stages)
        md << "| " << s.stage << " | " << std::round(s.seconds * 100) / 100 << " | " << s.items << " | "
           << (s.seconds > 0 ? std::round(s.items / s.seconds * 10) / 10 : 0) << " |\n";
    md << "\n## Inputs\n\n| | |\n|---|---|\n";
    md << "| OSM | " << c.osm << " |\n| imagery | " << (c.imagery.empty() ? "(none)" : c.imagery) << " |\n";
    if (!c.weights.empty()) md << "| weights | " << c.weights << " |\n";
    if (!c.ground_truth.empty()) md << "| ground truth | " << c.ground_truth << " |\n";
    md << "| local frame | " << in.map->crs.proj_string() << " |\n";
    md << "| tiles | stride " << c.stride_m << " m, " << (c.north_up ? "north-up" : "road-aligned") << ", batch "
       << c.batch << " |\n";
    write_file_atomic(out / "report.md", md.str());
}

}  // namespace pipeline
