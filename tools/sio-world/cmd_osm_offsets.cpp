// sio-world osm-offsets: how far real OSM ways lie from the true road centres of an aerial-lanes tile's lane
// graph (host/world/osm_offsets.h; figures in docs/benchmarks/osm-offsets.md).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "host/osm/osm.h"
#include "host/world/osm_offsets.h"

namespace sio_world {
namespace {

namespace hw = host::world;

struct OffsetsArgs {
    std::string osm, json, samples_csv;
    std::vector<std::string> lanes;
    std::vector<std::string> classes = host::osm::default_highway_classes();
    hw::OffsetConfig cfg;
    hw::ReportConfig report;
    double edge_margin_m = 10.0;
};

nlohmann::json stats_json(const hw::OffsetStats& s) {
    return {{"ways", s.ways},
            {"samples", s.samples},
            {"matched", s.matched},
            {"median_m", s.median_m},
            {"p90_m", s.p90_m},
            {"max_m", s.max_m},
            {"mean_signed_m", s.mean_signed_m},
            {"median_rotation_deg", s.median_rotation_deg}};
}

nlohmann::json class_json(const hw::ClassOffsets& c) {
    const hw::LaneAgreement& l = c.lanes;
    return {{"highway", c.highway},
            {"ways_not_in_truth", c.ways_not_in_truth},
            {"lateral_m", stats_json(c.raw)},
            {"residual_m", stats_json(c.residual)},
            {"lanes",
             {{"ways", l.ways},
              {"untagged", l.untagged},
              {"agree", l.agree},
              {"osm_more", l.osm_more},
              {"osm_fewer", l.osm_fewer}}}};
}

void print_row(const hw::ClassOffsets& c) {
    const hw::OffsetStats &r = c.raw, &q = c.residual;
    const hw::LaneAgreement& l = c.lanes;
    std::printf("%-14s %4d %4d %6d %5.1f%% | %5.2f %5.2f %6.2f | %5.2f %5.2f %6.2f | %4.1f | %4d %4d %4d %4d %4d\n",
                c.highway.c_str(), r.ways, c.ways_not_in_truth, r.samples,
                r.samples ? 100.0 * r.matched / r.samples : 0.0, r.median_m, r.p90_m, r.max_m, q.median_m, q.p90_m,
                q.max_m, r.median_rotation_deg, l.ways - l.untagged, l.agree, l.osm_more, l.osm_fewer, l.untagged);
}

nlohmann::json report_json(const hw::OffsetReport& rep) {
    nlohmann::json j;
    j["shift_m"] = {rep.shift_m.x(), rep.shift_m.y()};
    j["shift_norm_m"] = rep.shift_m.norm();
    j["classes"] = nlohmann::json::array();
    for (const hw::ClassOffsets& c : rep.classes) j["classes"].push_back(class_json(c));
    j["all"] = class_json(rep.all);
    const hw::WayOffsetStats& pw = rep.per_way;
    j["per_way"] = {{"ways", pw.ways},
                    {"offset_median_m", pw.offset_median_m},
                    {"offset_p90_m", pw.offset_p90_m},
                    {"offset_max_m", pw.offset_max_m},
                    {"deviation_median_m", pw.deviation_median_m},
                    {"deviation_p90_m", pw.deviation_p90_m},
                    {"steady_deviation_median_m", pw.steady_deviation_median_m},
                    {"steady_deviation_p90_m", pw.steady_deviation_p90_m}};
    return j;
}

void print_table(const hw::OffsetReport& rep) {
    std::printf("%-14s %4s %4s %6s %6s | %-18s | %-18s | %4s | %-24s\n", "highway", "ways", "out", "samp", "match",
                "lateral med p90 max", "residual med p90 max", "rot", "lanes: tagged = > < none");
    for (const hw::ClassOffsets& c : rep.classes) print_row(c);
    print_row(rep.all);
    const hw::WayOffsetStats& pw = rep.per_way;
    std::printf(
        "per way (%d ways with >= 5 matched samples), residual: |way offset| median %.2f, p90 %.2f, max %.2f m; "
        "samples about their way's offset: median %.2f, p90 %.2f m (where the truth keeps the way's usual lane count: "
        "median %.2f, p90 %.2f m)\n",
        pw.ways, pw.offset_median_m, pw.offset_p90_m, pw.offset_max_m, pw.deviation_median_m, pw.deviation_p90_m,
        pw.steady_deviation_median_m, pw.steady_deviation_p90_m);
}

void write_samples(std::ofstream& f, const std::string& tile, const std::vector<hw::MeasuredWay>& ways,
                   const std::vector<hw::OffsetSample>& samples, const Eigen::Vector2d& shift) {
    for (const hw::OffsetSample& s : samples) {
        const hw::MeasuredWay& w = ways[static_cast<std::size_t>(s.way)];
        f << tile << ',' << w.way_id << ',' << w.highway << ',' << w.oneway << ','
          << (w.lanes ? std::to_string(*w.lanes) : "") << ',' << s.p_local.x() << ',' << s.p_local.y() << ','
          << s.matched << ',' << s.lateral_m << ',' << (s.matched ? s.lateral_m - s.normal.dot(shift) : 0.0) << ','
          << s.normal.x() << ',' << s.normal.y() << ',' << s.rotation_deg << ',' << s.true_lanes << '\n';
    }
}

void run(const OffsetsArgs& a) {
    nlohmann::json out;
    out["osm"] = a.osm;
    out["config"] = {{"step_m", a.cfg.step_m},
                     {"search_m", a.cfg.search_m},
                     {"max_angle_deg", a.cfg.max_angle_deg},
                     {"end_slack_m", a.cfg.end_slack_m},
                     {"min_way_match_share", a.report.min_way_match_share},
                     {"edge_margin_m", a.edge_margin_m},
                     {"highway_classes", a.classes}};
    std::ofstream csv;
    if (!a.samples_csv.empty()) {
        csv.open(a.samples_csv);
        csv << "tile,way_id,highway,oneway,osm_lanes,x_m,y_m,matched,lateral_m,residual_m,normal_x,normal_y,rotation_"
               "deg,true_lanes\n";
    }
    // Pooled over the tiles: each tile's samples less its own shift, so the pool holds residuals only.
    std::vector<hw::MeasuredWay> pool_ways;
    std::vector<hw::OffsetSample> pool_samples;
    for (const std::string& lanes : a.lanes) {
        const host::hdmap::AerialLanesTile tile = host::hdmap::read_aerial_lanes(lanes);
        const std::vector<hw::MeasuredWay> ways = hw::tile_osm_ways(a.osm, tile, a.classes);
        const hw::TrueCentres truth = hw::true_centres(tile.graph);
        const double hx = 0.5 * tile.width_px * tile.m_per_px - a.edge_margin_m,
                     hy = 0.5 * tile.height_px * tile.m_per_px - a.edge_margin_m;
        const auto inside = [&](const Eigen::Vector2d& p) { return std::abs(p.x()) <= hx && std::abs(p.y()) <= hy; };
        const std::vector<hw::OffsetSample> samples = hw::measure_offsets(ways, truth, a.cfg, inside);
        const hw::OffsetReport rep = hw::report_offsets(ways, samples, a.report);
        std::printf(
            "%s over %s: %d OSM ways measured, %d left out (under %.0f %% of their samples matched: not in the lane "
            "graph); samples every %.1f m inside the image less %.0f m at the edges, matched within %.0f m and %.0f "
            "deg; "
            "true centres: %zu roads, %zu carriageways\n",
            a.osm.c_str(), lanes.c_str(), rep.all.raw.ways, rep.all.ways_not_in_truth,
            100 * a.report.min_way_match_share, a.cfg.step_m, a.edge_margin_m, a.cfg.search_m, a.cfg.max_angle_deg,
            truth.roads.size(), truth.carriageways.size());
        std::printf(
            "constant shift of OSM against the tile (fitted; the georeference's part): (%+.2f, %+.2f) m east/north, "
            "|s| = %.2f m\n",
            rep.shift_m.x(), rep.shift_m.y(), rep.shift_m.norm());
        print_table(rep);
        nlohmann::json t = report_json(rep);
        t["lanes"] = lanes;
        t["true_centres"] = {{"roads", truth.roads.size()}, {"carriageways", truth.carriageways.size()}};
        out["tiles"].push_back(t);
        if (csv.is_open()) write_samples(csv, lanes, ways, samples, rep.shift_m);
        const int base = static_cast<int>(pool_ways.size());
        pool_ways.insert(pool_ways.end(), ways.begin(), ways.end());
        for (hw::OffsetSample s : samples) {
            s.way += base;
            if (s.matched) s.lateral_m -= s.normal.dot(rep.shift_m);
            pool_samples.push_back(s);
        }
    }
    if (a.lanes.size() > 1) {
        hw::ReportConfig pooled = a.report;
        pooled.fit_shift = false;
        const hw::OffsetReport rep = hw::report_offsets(pool_ways, pool_samples, pooled);
        std::printf("all %zu tiles, each less its own shift (lateral = residual):\n", a.lanes.size());
        print_table(rep);
        out["pooled"] = report_json(rep);
    }
    if (csv.is_open() && !csv) throw std::runtime_error(a.samples_csv + ": cannot write");
    if (!a.json.empty()) {
        std::ofstream f(a.json);
        f << out.dump(2) << "\n";
        if (!f) throw std::runtime_error(a.json + ": cannot write");
    }
}

}  // namespace

void add_osm_offsets(CLI::App& app) {
    auto a = std::make_shared<OffsetsArgs>();
    CLI::App* c = app.add_subcommand(
        "osm-offsets", "Measure how far real OSM ways lie from the true road centres of an aerial-lanes tile");
    c->add_option("--osm", a->osm, "OSM file (.osm, .osm.pbf, .osm.bz2) covering the tile")->required();
    c->add_option("--lanes", a->lanes, "sat_N_lanes.json of ../shared/data/aerial-lanes; several: each, then pooled")
        ->required()
        ->delimiter(',');
    c->add_option("--json", a->json, "write the figures as JSON");
    c->add_option("--samples", a->samples_csv, "write every sample as CSV");
    c->add_option("--classes", a->classes, "highway classes measured (default: host/osm's drivable classes)")
        ->delimiter(',');
    c->add_option("--step", a->cfg.step_m, "sample spacing along each way (m)")->check(CLI::PositiveNumber);
    c->add_option("--search", a->cfg.search_m, "farthest true centre line matched (m)")->check(CLI::PositiveNumber);
    c->add_option("--angle", a->cfg.max_angle_deg, "largest angle between way and true line (deg)")
        ->check(CLI::Range(1.0, 90.0));
    c->add_option("--min-match", a->report.min_way_match_share, "a way counts when this share of its samples matched")
        ->check(CLI::Range(0.0, 1.0));
    c->add_option("--edge-margin", a->edge_margin_m, "samples this close to the image edge are left out (m)")
        ->check(CLI::NonNegativeNumber);
    c->callback([a] { run(*a); });
}

}  // namespace sio_world
