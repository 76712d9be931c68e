#include "config.h"

#include "files.h"

#include "host/mapper/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <filesystem>
#include <map>

#include <sys/resource.h>

namespace pipeline {

double peak_rss_mb() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KB on Linux
}
using nlohmann::json;

namespace {

// "key=value" settings onto the named fields of a config; flag names the option in errors.
struct Fields {
    std::map<std::string, double*> reals;
    std::map<std::string, int*> ints;
    std::map<std::string, bool*> flags;
};

void apply_settings(const char* flag, const std::vector<std::string>& settings, const Fields& f) {
    for (const std::string& kv : settings) {
        const size_t eq = kv.find('=');
        const std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
            throw InputError(std::string(flag) + " " + kv + ": expected key=value with a number >= 0");
        if (auto r = f.reals.find(key); r != f.reals.end())
            *r->second = v;
        else if (auto i = f.ints.find(key); i != f.ints.end() && v == std::floor(v) &&
                                            v <= std::numeric_limits<int>::max())  // the cast is defined
            *i->second = static_cast<int>(v);
        else if (auto b = f.flags.find(key); b != f.flags.end() && (v == 0 || v == 1))
            *b->second = v == 1;
        else {
            std::string known;
            for (const auto& [k, _] : f.reals) known += " " + k;
            for (const auto& [k, _] : f.ints) known += " " + k;
            for (const auto& [k, _] : f.flags) known += " " + k;
            throw InputError(std::string(flag) + " " + kv + ": unknown key, or not an integer in range (keys:" + known +
                             ")");
        }
    }
}

}  // namespace

void apply_mapper_settings(const std::vector<std::string>& settings, host::mapper::MapperConfig& m) {
    Fields f;
    f.reals = {{"cluster_eps_m", &m.cluster_eps_m},
               {"graph_eps_m", &m.graph_eps_m},
               {"vertex_merge_m", &m.vertex_merge_m},
               {"cover_m", &m.cover_m},
               {"branch_eps_m", &m.branch_eps_m},
               {"min_lane_length_m", &m.min_lane_length_m},
               {"join_m", &m.join_m},
               {"join_angle_rad", &m.join_angle_rad},
               {"kink_window_m", &m.kink_window_m},
               {"kink_turn_rad", &m.kink_turn_rad},
               {"across_radius_m", &m.across.radius_m},
               {"across_angle_rad", &m.across.max_angle_rad},
               {"across_min_m", &m.across.min_across_m},
               {"across_share", &m.across.min_share},
               {"fuse_m", &m.fuse_m},
               {"fuse_angle_rad", &m.fuse_angle_rad},
               {"fuse_step_m", &m.fuse_step_m},
               {"fuse_min_piece_m", &m.fuse_min_piece_m},
               {"fuse_depart_m", &m.fuse_depart_m},
               {"fuse_short_m", &m.fuse_short_m},
               {"fuse_short_radius_m", &m.fuse_short_radius_m},
               {"fuse_root_m", &m.fuse_root_m},
               {"fuse_root_lateral_m", &m.fuse_root_lateral_m},
               {"fuse_root_slant_m", &m.fuse_root_slant_m},
               {"min_line_length_m", &m.min_line_length_m},
               {"bridge_m", &m.bridge_m},
               {"bridge_angle_rad", &m.bridge_angle_rad},
               {"bridge_lateral_m", &m.bridge_lateral_m}};
    f.ints = {{"cluster_min_pts", &m.cluster_min_pts},       {"graph_min_pts", &m.graph_min_pts},
              {"max_branch_rounds", &m.max_branch_rounds},   {"min_lane_points", &m.min_lane_points},
              {"fuse_cut_crossings", &m.fuse_cut_crossings}, {"bridge_road_mouths", &m.bridge_road_mouths}};
    apply_settings("--mapper", settings, f);
}

void apply_lanelet_settings(const std::vector<std::string>& settings, host::lanelet::LaneletConfig& l) {
    Fields f;
    f.reals = {{"min_lane_width_m", &l.min_lane_width_m},
               {"max_lane_width_m", &l.max_lane_width_m},
               {"default_lane_width_m", &l.default_lane_width_m},
               {"station_step_m", &l.station_step_m},
               {"reference_smoothing_m", &l.reference_smoothing_m},
               {"reach_margin_m", &l.reach_margin_m},
               {"recentre_max_m", &l.recentre_max_m},
               {"recentre_inside_m", &l.recentre_inside_m},
               {"recentre_window_m", &l.recentre_window_m},
               {"max_angle_deg", &l.max_angle_deg},
               {"duplicate_merge_m", &l.duplicate_merge_m},
               {"track_gate_m", &l.track_gate_m},
               {"max_gap_m", &l.max_gap_m},
               {"max_link_gap_m", &l.max_link_gap_m},
               {"link_gate_m", &l.link_gate_m},
               {"min_track_m", &l.min_track_m},
               {"min_piece_m", &l.min_piece_m},
               {"snap_m", &l.snap_m},
               {"junction_margin_m", &l.junction_margin_m},
               {"max_unpainted_end_m", &l.max_unpainted_end_m},
               {"junction_tail_dev_m", &l.junction_tail_dev_m},
               {"junction_tail_window_m", &l.junction_tail_window_m},
               {"junction_tail_max_m", &l.junction_tail_max_m},
               {"clip_margin_m", &l.clip_margin_m},
               {"chain_max_deg", &l.chain_max_deg},
               {"straight_max_deg", &l.straight_max_deg},
               {"u_turn_min_deg", &l.u_turn_min_deg},
               {"data_edge_margin_m", &l.data_edge_margin_m},
               {"u_turn_radius_m", &l.u_turn_radius_m},
               {"junction_step_m", &l.junction_step_m},
               {"simplify_m", &l.simplify_m}};
    f.flags = {{"dead_end_u_turns", &l.dead_end_u_turns}, {"clip_to_data_box", &l.clip_to_data_box}};
    apply_settings("--lanelet", settings, f);
}

host::lanelet::LaneletConfig lanelet_config(const RunConfig& c) {
    host::lanelet::LaneletConfig lc;
    lc.left_hand_traffic = c.left_hand_traffic;
    apply_lanelet_settings(c.lanelet_settings, lc);
    try {
        host::lanelet::check_config(lc);
    } catch (const host::hdmap::Error& e) { throw InputError(std::string("--lanelet: ") + e.what()); }
    return lc;
}

host::mapper::MapperConfig mapper_config(const RunConfig& c) {
    host::mapper::MapperConfig mc;
    mc.threshold = c.threshold;
    apply_mapper_settings(c.mapper_settings, mc);
    try {
        host::mapper::check_config(mc);
    } catch (const host::mapper::Error& e) { throw InputError(std::string("--mapper: ") + e.what()); }
    return mc;
}

namespace {

// merge_config without the translation of a manifest's json::exception.
RunConfig merge_config_of(const ShardSet& set, const std::vector<std::string>& dirs, const std::string& out) {
    const json& fp = set.fingerprint;
    const auto path = [&](const char* key) {
        return fp.value(key, json()).is_object() ? fp[key].value("path", "") : std::string();
    };
    RunConfig c;
    c.osm = path("osm");
    c.imagery = path("imagery");
    c.weights = path("weights");
    c.ground_truth = path("ground_truth");
    c.imagery_crs = fp.value("imagery_crs", c.imagery_crs);
    c.aerial_lanes = fp.value("aerial_lanes", false);
    c.oracle = fp.value("oracle", false);
    c.batch = fp.value("batch", c.batch);
    c.fp16_weights = fp.value("fp16_weights", false);
    c.stride_m = fp.value("stride_m", c.stride_m);
    c.north_up = fp.value("north_up", false);
    c.highway_classes = fp.value("highway_classes", std::vector<std::string>{});
    if (fp.value("bbox", json()).is_array()) c.bbox = fp["bbox"].get<std::array<double, 4>>();
    c.threshold = set.mapping.value("threshold", c.threshold);
    c.mapper_settings = set.mapping.value("mapper_settings", std::vector<std::string>{});
    c.left_hand_traffic = set.mapping.value("left_hand_traffic", false);
    c.lanelet_settings = set.mapping.value("lanelet_settings", std::vector<std::string>{});
    c.merge_shards = dirs;
    c.out = out;
    return c;
}

}  // namespace

RunConfig merge_config(const ShardSet& set, const std::vector<std::string>& dirs, const std::string& out) {
    try {
        return merge_config_of(set, dirs, out);
    } catch (const json::exception& e) {
        // A setting of the wrong type in the manifests ("batch": "8"): found by tests/fuzz (fuzz_run_json).
        const std::string where =
            dirs.empty() ? std::string("merge") : (std::filesystem::path(dirs.front()) / "run.json").string();
        throw InputError(where + ": a run setting of the wrong type (" + e.what() + ")");
    }
}

}  // namespace pipeline
