// map_diff: where a constructed map misses its ground truth. Matches the two maps' edges as `sio-mapper eval`
// does (host/eval defaults) and writes, for the worst places, crops of both maps: the run's lane points grey
// (so a miss of the tiling - no points - shows apart from a miss of the mapper), ground truth thin cyan,
// unmatched ground-truth edges red, matched ones green with their cost (cm) when above 10 cm, constructed lines
// magenta.
//   map_diff <run dir of sio-mapper run, default tiling> <its --osm> <ground truth: Lanelet2 .osm | Argoverse
//            log_map_archive*.json>      (writes <run dir>/diff/worst_K.png per line, edge_K.png close-ups)
// A diagnostic for docs/benchmarks/mapper.md, not a benchmark: no timing. It repeats the run's frame and tile
// placement (tools/sio-mapper/pipeline.cpp) to place the lane images' points.
#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "host/eval/map_metrics.h"
#include "host/hdmap/io.h"
#include "host/mapper/lane_points.h"
#include "host/osm/osm.h"
#include "host/tiling/tiles.h"

namespace {

host::hdmap::Map read_ground_truth(const std::string& path, const host::geo::LatLon& origin) {
    host::hdmap::ReadOptions o;
    o.origin = origin;
    if (path.size() > 4 && path.substr(path.size() - 4) == ".osm") return host::hdmap::read_lanelet2(path, o);
    return host::hdmap::read_argoverse2(path, std::nullopt, o);
}

struct Run {
    host::geo::LatLon origin;
    std::vector<Eigen::Vector2d> points;
};

// The run's frame and its lane images' points (the batch format of tools/sio-mapper/pipeline.cpp).
Run read_run(const std::filesystem::path& dir, const std::string& osm_path) {
    const host::osm::RoadSet roads = host::osm::read_roads(osm_path);
    double lat0 = 1e9, lat1 = -1e9, lon0 = 1e9, lon1 = -1e9;
    for (const auto& r : roads.roads)
        for (const auto& p : r.geometry)
            lat0 = std::min(lat0, p.lat_deg), lat1 = std::max(lat1, p.lat_deg), lon0 = std::min(lon0, p.lon_deg),
            lon1 = std::max(lon1, p.lon_deg);
    Run run;
    run.origin = {(lat0 + lat1) / 2, (lon0 + lon1) / 2};
    const host::geo::LocalFrame frame(run.origin);
    const auto net = host::tiling::make_road_network(roads.roads, frame, {});
    const auto tiles = host::tiling::place_tiles(net, {});
    std::vector<host::mapper::LanePoint> pts;
    for (int b = 0;; ++b) {
        char name[32];
        std::snprintf(name, sizeof name, "b%06d.bin", b);
        const auto path = dir / "lanes" / name;
        std::ifstream f(path, std::ios::binary);
        if (!f) break;
        const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        size_t at = 4;
        uint32_t n = 0;
        std::memcpy(&n, bytes.data() + at, 4);
        at += 4;
        for (uint32_t k = 0; k < n; ++k) {
            uint32_t index = 0;
            std::memcpy(&index, bytes.data() + at, 4);
            at += 4;
            if (!bytes[at++]) continue;
            host::mapper::LaneImage li;
            li.width = li.height = 256;
            li.prob.resize(3 * 256 * 256);
            for (size_t i = 0; i < li.prob.size(); ++i) li.prob[i] = static_cast<uint8_t>(bytes[at + i]) / 255.0f;
            at += li.prob.size();
            li.geometry = tiles.at(index).geometry;
            host::mapper::append_lane_points(li, 0, 0.5f, pts);
        }
    }
    for (const auto& p : pts) run.points.push_back(p.p_local);
    return run;
}

void crop(const std::string& file, const Eigen::Vector2d& centre, double half_m, const host::eval::EdgeMatching& m,
          const std::vector<host::eval::EvalPolyline>& cons, const std::vector<host::eval::EvalPolyline>& gt,
          const std::vector<Eigen::Vector2d>& lane_points) {
    const double gsd = 0.05;
    const int n = static_cast<int>(2 * half_m / gsd);
    cv::Mat img(n, n, CV_8UC3, cv::Scalar(30, 30, 30));
    auto px = [&](const Eigen::Vector2d& p) {
        return cv::Point(static_cast<int>((p.x() - centre.x() + half_m) / gsd),
                         static_cast<int>((centre.y() + half_m - p.y()) / gsd));
    };
    auto line = [&](const std::vector<Eigen::Vector2d>& l, cv::Scalar bgr, int w) {
        std::vector<cv::Point> pts;
        for (const auto& p : l) pts.push_back(px(p));
        cv::polylines(img, pts, false, bgr, w, cv::LINE_AA);
    };
    for (const auto& p : lane_points) {
        const cv::Point q = px(p);
        if (q.x >= 0 && q.y >= 0 && q.x < n && q.y < n) cv::circle(img, q, 2, {110, 110, 110}, -1);
    }
    for (const auto& l : gt) line(l.points_local, {255, 255, 0}, 1);
    for (const auto& l : cons) line(l.points_local, {255, 0, 255}, 1);
    std::vector<int> matched(m.ground_truth.size(), -1);
    for (size_t k = 0; k < m.matches.size(); ++k)
        matched[static_cast<size_t>(m.matches[k].ground_truth)] = static_cast<int>(k);
    for (size_t g = 0; g < m.ground_truth.size(); ++g) {
        const auto& e = m.ground_truth[g];
        const cv::Scalar c = matched[g] < 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0);
        cv::circle(img, px(e.start_local), 4, c, -1);
        cv::circle(img, px(e.end_local), 4, c, -1);
        if (matched[g] >= 0) {
            const auto& mm = m.matches[static_cast<size_t>(matched[g])];
            const auto& ce = m.constructed[static_cast<size_t>(mm.constructed)];
            cv::line(img, px(e.start_local), px(mm.reversed ? ce.end_local : ce.start_local), {0, 255, 255}, 1);
            cv::line(img, px(e.end_local), px(mm.reversed ? ce.start_local : ce.end_local), {0, 255, 255}, 1);
            if (mm.cost_m > 0.1)
                cv::putText(img, std::to_string(static_cast<int>(mm.cost_m * 100)),
                            px(0.5 * (e.start_local + e.end_local)), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 255, 255}, 1);
        }
    }
    cv::imwrite(file, img);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: map_diff <run dir> <its --osm> <ground truth .osm | log_map_archive*.json>\n");
        return 2;
    }
    try {
        const std::filesystem::path dir(argv[1]);
        const Run run = read_run(dir, argv[2]);
        host::hdmap::ReadOptions ro;
        ro.origin = run.origin;
        const host::hdmap::Map map = host::hdmap::read_geojson((dir / "map.geojson").string(), ro);
        const host::hdmap::Map truth = read_ground_truth(argv[3], run.origin);
        const std::filesystem::path out = dir / "diff";
        std::filesystem::create_directories(out);
        const auto cons = host::eval::lane_polylines(map), gt = host::eval::lane_polylines(truth);
        const host::eval::EvalOptions o;
        const host::eval::EdgeMatching m = host::eval::match_edges(cons, gt, o);
        std::vector<double> cost(m.ground_truth.size(), -1.0);
        for (const auto& mm : m.matches) cost[static_cast<size_t>(mm.ground_truth)] = mm.cost_m;
        // Per ground-truth line: edges, unmatched, mean cost; then the lines worst first.
        struct Line {
            int index, edges = 0, unmatched = 0;
            double cost_sum = 0.0;
            Eigen::Vector2d mid = Eigen::Vector2d::Zero();
        };
        std::vector<Line> lines(gt.size());
        for (size_t i = 0; i < gt.size(); ++i) lines[i].index = static_cast<int>(i);
        for (size_t g = 0; g < m.ground_truth.size(); ++g) {
            Line& l = lines[static_cast<size_t>(m.ground_truth[g].polyline)];
            ++l.edges;
            if (cost[g] < 0) {
                ++l.unmatched;
                l.mid = 0.5 * (m.ground_truth[g].start_local + m.ground_truth[g].end_local);
            } else {
                l.cost_sum += cost[g];
                if (l.unmatched == 0) l.mid = 0.5 * (m.ground_truth[g].start_local + m.ground_truth[g].end_local);
            }
        }
        int64_t matched = 0;
        double sum = 0.0, over = 0.0;
        int n_over = 0;
        for (const double c : cost)
            if (c >= 0) {
                ++matched;
                sum += c;
                if (c > 0.25) over += c, ++n_over;
            }
        std::printf(
            "ground-truth edges %zu, matched %lld (%.2f %%), D_v %.4f m; %d matches > 0.25 m carry %.1f %% of the "
            "cost\n",
            m.ground_truth.size(), static_cast<long long>(matched), 100.0 * matched / m.ground_truth.size(),
            sum / matched, n_over, 100.0 * over / sum);
        // Unmatched ground-truth edges with no lane point in the 3 x 3 one-metre cells around their midpoint were
        // never imaged (the tiling's or the OSM prior's miss); the others had points the mapper did not map.
        std::unordered_map<uint64_t, int> cells;
        auto key = [](double x, double y) {
            return (static_cast<uint64_t>(static_cast<uint32_t>(static_cast<int64_t>(std::floor(x)))) << 32) |
                   static_cast<uint32_t>(static_cast<int64_t>(std::floor(y)));
        };
        for (const auto& p : run.points) ++cells[key(p.x(), p.y())];
        int unimaged = 0, unmatched = 0;
        for (size_t g = 0; g < m.ground_truth.size(); ++g) {
            if (cost[g] >= 0) continue;
            ++unmatched;
            const Eigen::Vector2d c = 0.5 * (m.ground_truth[g].start_local + m.ground_truth[g].end_local);
            bool seen = false;
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy) seen |= cells.count(key(c.x() + dx, c.y() + dy)) > 0;
            unimaged += !seen;
        }
        std::printf(
            "unmatched ground-truth edges %d: %d with no lane point within 1-2 m of the midpoint (never imaged), "
            "%d imaged\n",
            unmatched, unimaged, unmatched - unimaged);
        std::sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) {
            return a.unmatched != b.unmatched ? a.unmatched > b.unmatched : a.cost_sum > b.cost_sum;
        });
        for (size_t k = 0; k < std::min<size_t>(lines.size(), 25); ++k) {
            const Line& l = lines[k];
            const auto& pl = gt[static_cast<size_t>(l.index)];
            std::printf(
                "gt line %d class %d length %.1f m: %d edges, %d unmatched, cost sum %.2f m, at (%.1f, %.1f)\n",
                l.index, static_cast<int>(pl.lane_class),
                [&] {
                    double s = 0;
                    for (size_t i = 1; i < pl.points_local.size(); ++i)
                        s += (pl.points_local[i] - pl.points_local[i - 1]).norm();
                    return s;
                }(),
                l.edges, l.unmatched, l.cost_sum, l.mid.x(), l.mid.y());
            if (k < 12)
                crop((out / ("worst_" + std::to_string(k) + ".png")).string(), l.mid, 30.0, m, cons, gt, run.points);
        }
        // The costliest matched edges, close-ups 16 m wide, at least 10 m apart.
        std::vector<size_t> order;
        for (size_t g = 0; g < cost.size(); ++g)
            if (cost[g] > 0.25) order.push_back(g);
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cost[a] > cost[b]; });
        std::vector<Eigen::Vector2d> shown;
        for (const size_t g : order) {
            const Eigen::Vector2d c = 0.5 * (m.ground_truth[g].start_local + m.ground_truth[g].end_local);
            if (std::any_of(shown.begin(), shown.end(),
                            [&](const Eigen::Vector2d& q) { return (q - c).norm() < 10.0; }))
                continue;
            std::printf("edge close-up %zu: cost %.2f m at (%.1f, %.1f)\n", shown.size(), cost[g], c.x(), c.y());
            crop((out / ("edge_" + std::to_string(shown.size()) + ".png")).string(), c, 8.0, m, cons, gt, run.points);
            shown.push_back(c);
            if (shown.size() == 12) break;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "map_diff: %s\n", e.what());
        return 1;
    }
    return 0;
}
