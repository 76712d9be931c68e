// Report assembly and its JSON / Markdown renderings.
#include "host/eval/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "host/eval/error.h"

namespace host::eval {

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string fmt(double v, const char* spec, const char* unit = "") {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, spec, v);
    return std::string(buf) + unit;
}
std::string pct(double v) { return fmt(v, "%.2f", " %"); }
std::string metres(double v) { return fmt(v, "%.4f", " m"); }
std::string frac(double v) { return fmt(v, "%.4f"); }
std::string name(size_t k) { return std::string(lane_class_name(static_cast<LaneClass>(k))); }

const char* objective_name(MatchObjective o) {
    return o == MatchObjective::kMissPenalty ? "miss_penalty" : "max_cardinality";
}

json options_json(const EvalOptions& o) {
    return {{"edge_length_m", o.edge_length_m},
            {"split", o.split == EdgeSplit::kAnchored ? "anchored" : "equal_pieces"},
            {"gate_m", o.gate_m},
            {"class_aware", o.class_aware},
            {"orientation_free", o.orientation_free},
            {"objective", objective_name(o.objective)},
            {"accuracy_thresholds_m", o.accuracy_thresholds_m},
            {"chamfer_thresholds_m", o.chamfer_thresholds_m},
            {"chamfer_step_m", o.chamfer_step_m}};
}

json precision_json(const PrecisionMetrics& p) {
    return {{"constructed_edges", p.constructed_edges},
            {"matched_constructed_edges", p.matched_constructed_edges},
            {"edge_precision_pct", num(p.edge_precision_pct)},
            {"edge_f_score_pct", num(p.edge_f_score_pct)},
            {"constructed_lines", p.constructed_lines},
            {"ground_truth_lines", p.ground_truth_lines},
            {"constructed_length_m", p.constructed_length_m},
            {"ground_truth_length_m", p.ground_truth_length_m},
            {"length_ratio", num(p.length_ratio)},
            {"matched_ground_truth_lines", p.matched_ground_truth_lines},
            {"fragmentation", num(p.fragmentation)},
            {"median_constructed_length_m", num(p.median_constructed_length_m)}};
}

json map_json(const MapMetrics& m) {
    json acc = json::array();
    for (const AccuracyAt& a : m.accuracy)
        acc.push_back({{"theta_m", a.theta_m},
                       {"matched_below", a.matched_below},
                       {"accuracy_pct", num(a.accuracy_pct)},
                       {"accuracy_of_matched_pct", num(a.accuracy_of_matched_pct)}});
    json per_class = json::object(), type_acc = json::object(), counts = json::array(), classes = json::array();
    json precision_per_class = json::object();
    for (size_t k = 0; k < kNumClasses; ++k) {
        precision_per_class[name(k)] = precision_json(m.precision_per_class[k]);
        const ClassMapMetrics& c = m.per_class[k];
        per_class[name(k)] = {{"ground_truth_edges", c.ground_truth_edges},
                              {"matched", c.matched},
                              {"coverage_pct", num(c.coverage_pct)},
                              {"mean_vertex_distance_m", num(c.mean_vertex_distance_m)}};
        type_acc[name(k)] = num(m.type_accuracy_pct[k]);
        counts.push_back(m.confusion[k]);
        classes.push_back(name(k));
    }
    return {
        {"constructed_edges", m.constructed_edges},
        {"ground_truth_edges", m.ground_truth_edges},
        {"matched", m.matched},
        {"reversed_matches", m.reversed_matches},
        {"candidate_pairs", m.candidate_pairs},
        {"coverage_pct", num(m.coverage_pct)},
        {"accuracy", acc},
        {"mean_vertex_distance_m", num(m.mean_vertex_distance_m)},
        {"matched_constructed_pct", num(m.matched_constructed_pct)},  // the old name of edge_precision_pct
        {"edge_precision_pct", num(m.precision.edge_precision_pct)},
        {"per_class", per_class},
        {"precision", {{"total", precision_json(m.precision)}, {"per_class", precision_per_class}}},
        {"confusion", {{"rows", "ground_truth"}, {"cols", "constructed"}, {"classes", classes}, {"counts", counts}}},
        {"type_accuracy_pct", type_acc},
        {"type_accuracy_total_pct", num(m.type_accuracy_total_pct)}};
}

json chamfer_counts_json(const ChamferCounts& c) {
    return {{"precision", num(c.precision())},
            {"recall", num(c.recall())},
            {"f1", num(c.f1())},
            {"predicted_points", c.predicted_points},
            {"predicted_tp", c.predicted_tp},
            {"ground_truth_points", c.ground_truth_points},
            {"ground_truth_tp", c.ground_truth_tp}};
}

json pixel_json(const PixelMetrics& p) {
    json per_class = json::object();
    for (size_t k = 0; k < kNumClasses; ++k) {
        const PixelCounts& c = p.per_class[k];
        per_class[name(k)] = {{"accuracy_pct", num(c.accuracy_pct())},
                              {"iou", num(c.iou())},
                              {"lane_ratio_pct", num(c.lane_ratio_pct())},
                              {"tp", c.tp},
                              {"fp", c.fp},
                              {"fn", c.fn},
                              {"tn", c.tn}};
    }
    return {{"threshold", p.options.threshold},
            {"argmax", p.options.argmax},
            {"images", p.images},
            {"per_class", per_class},
            {"accuracy_total_pct", num(p.accuracy_total_pct)},
            {"miou_total", num(p.miou_total)},
            {"lane_ratio_total_pct", num(p.lane_ratio_total_pct)}};
}

// Beside C_m: how much of the constructed map is right (precision, F), how much of it there is (length ratio)
// and in how many pieces (fragmentation, median line length).
void precision_markdown(std::ostringstream& md, const MapMetrics& m) {
    md << "| class | C_m | edge precision | edge F-score | length ratio | fragmentation | median line length |\n"
          "| --- | --- | --- | --- | --- | --- | --- |\n";
    for (size_t k = 0; k <= kNumClasses; ++k) {
        const bool total = k == kNumClasses;
        const PrecisionMetrics& p = total ? m.precision : m.precision_per_class[k];
        md << "| " << (total ? std::string("total") : name(k)) << " | "
           << pct(total ? m.coverage_pct : m.per_class[k].coverage_pct) << " | " << pct(p.edge_precision_pct) << " | "
           << pct(p.edge_f_score_pct) << " | " << frac(p.length_ratio) << " | " << fmt(p.fragmentation, "%.2f") << " | "
           << fmt(p.median_constructed_length_m, "%.2f", " m") << " |\n";
    }
    md << "\n";
}

void map_markdown(std::ostringstream& md, const EvalOptions& o, const MapMetrics& m) {
    md << "## Map metrics\n\n";
    md << "Edges of ~" << o.edge_length_m << " m ("
       << (o.split == EdgeSplit::kAnchored ? "constructed lines anchored" : "equal pieces") << "), gate " << o.gate_m
       << " m, objective " << objective_name(o.objective) << (o.class_aware ? ", class-aware" : ", class-agnostic")
       << (o.orientation_free ? ", orientation-free" : ", directed") << " matching: " << m.matched << " of "
       << m.ground_truth_edges << " ground-truth edges matched (" << m.constructed_edges << " constructed edges, "
       << m.reversed_matches << " matched reversed).\n\n";
    md << "| metric | value | of matched pairs |\n| --- | --- | --- |\n";
    md << "| C_m | " << pct(m.coverage_pct) << " | |\n";
    for (const AccuracyAt& a : m.accuracy)
        md << "| A_m(" << a.theta_m << " m) | " << pct(a.accuracy_pct) << " | " << pct(a.accuracy_of_matched_pct)
           << " |\n";
    md << "| D_v | " << metres(m.mean_vertex_distance_m) << " | |\n";
    md << "| edge precision | " << pct(m.precision.edge_precision_pct) << " | |\n";
    md << "| type accuracy | " << pct(m.type_accuracy_total_pct) << " | |\n\n";

    md << "| ground-truth class | edges | matched | C_m | D_v | type accuracy |\n| --- | --- | --- | --- | --- | --- "
          "|\n";
    for (size_t k = 0; k < kNumClasses; ++k) {
        const ClassMapMetrics& c = m.per_class[k];
        md << "| " << name(k) << " | " << c.ground_truth_edges << " | " << c.matched << " | " << pct(c.coverage_pct)
           << " | " << metres(c.mean_vertex_distance_m) << " | " << pct(m.type_accuracy_pct[k]) << " |\n";
    }
    md << "\n";
    precision_markdown(md, m);
    md << "Confusion of matched edges (rows: ground truth, columns: constructed):\n\n| |";
    for (size_t k = 0; k < kNumClasses; ++k) md << " " << name(k) << " |";
    md << "\n| --- |";
    for (size_t k = 0; k < kNumClasses; ++k) md << " --- |";
    md << "\n";
    for (size_t g = 0; g < kNumClasses; ++g) {
        md << "| " << name(g) << " |";
        for (size_t c = 0; c < kNumClasses; ++c) md << " " << m.confusion[g][c] << " |";
        md << "\n";
    }
    md << "\n";
}

void chamfer_markdown(std::ostringstream& md, const EvalOptions& o, const std::vector<ChamferAt>& chamfer) {
    md << "## Chamfer precision / recall / F1\n\nSamples every " << o.chamfer_step_m
       << " m; a sample counts when the same-class polyline of the other map is closer than the threshold.\n\n";
    md << "| class |";
    for (const ChamferAt& at : chamfer)
        md << " P@" << at.threshold_m << " | R@" << at.threshold_m << " | F1@" << at.threshold_m << " |";
    md << "\n| --- |";
    for (size_t i = 0; i < chamfer.size(); ++i) md << " --- | --- | --- |";
    md << "\n";
    for (size_t k = 0; k <= kNumClasses; ++k) {
        md << "| " << (k < kNumClasses ? name(k) : std::string("total")) << " |";
        for (const ChamferAt& at : chamfer) {
            const ChamferCounts& c = k < kNumClasses ? at.per_class[k] : at.total;
            md << " " << frac(c.precision()) << " | " << frac(c.recall()) << " | " << frac(c.f1()) << " |";
        }
        md << "\n";
    }
    md << "\n";
}

void pixel_markdown(std::ostringstream& md, const PixelMetrics& p) {
    md << "## Pixel metrics\n\n"
       << p.images << " lane images, threshold " << p.options.threshold << (p.options.argmax ? ", argmax" : "")
       << ".\n\n";
    md << "| lane type | pixel accuracy | IoU | lane ratio |\n| --- | --- | --- | --- |\n";
    for (size_t k = 0; k < kNumClasses; ++k) {
        const PixelCounts& c = p.per_class[k];
        md << "| " << name(k) << " | " << pct(c.accuracy_pct()) << " | " << frac(c.iou()) << " | "
           << pct(c.lane_ratio_pct()) << " |\n";
    }
    md << "| total | " << pct(p.accuracy_total_pct) << " | " << frac(p.miou_total) << " (mean) | "
       << pct(p.lane_ratio_total_pct) << " |\n\n";
}

json lane_graph_json(const LaneGraphOptions& o, const LaneGraphMetrics& m) {
    const auto pr = [](const PrecisionRecall& x) {
        return json{{"precision", num(x.precision)}, {"recall", num(x.recall)}, {"f1", num(x.f1())}};
    };
    json topo = pr(m.topo);
    topo["seeds"] = m.topo_seeds;
    topo["mean_precision"] = num(m.topo_mean.precision);
    topo["mean_recall"] = num(m.topo_mean.recall);
    const RoutingMetrics& r = m.routing;
    return {{"options",
             {{"node_step_m", o.node_step_m},
              {"match_radius_m", o.match_radius_m},
              {"topo_budget_m", o.topo_budget_m},
              {"topo_seed_stride", o.topo_seed_stride},
              {"topo_directed", o.topo_directed},
              {"joint_merge_m", o.joint_merge_m},
              {"route_min_coverage", o.route_min_coverage},
              {"max_route_pairs", o.max_route_pairs},
              {"max_route_sources", o.max_route_sources},
              {"route_seed", o.route_seed}}},
            {"constructed_nodes", m.constructed_nodes},
            {"ground_truth_nodes", m.ground_truth_nodes},
            {"matched_nodes", m.matched_nodes},
            {"geo", pr(m.geo)},
            {"topo", topo},
            {"routing",
             {{"ground_truth_pairs", r.ground_truth_pairs},
              {"checked_pairs", r.checked_pairs},
              {"mapped_pairs", r.mapped_pairs},
              {"connected_pairs", r.connected_pairs},
              {"connected_share", num(r.connected_share())},
              {"connected_of_mapped_share", num(r.connected_of_mapped_share())},
              {"ground_truth_lanes", r.ground_truth_lanes},
              {"mapped_lanes", r.mapped_lanes},
              // The other way round (LaneGraphMetrics::routing_reverse): the routes' precision.
              {"precision", num(m.routing_reverse.connected_share())},
              {"precision_checked_pairs", m.routing_reverse.checked_pairs},
              {"precision_connected_pairs", m.routing_reverse.connected_pairs}}}};
}

void lane_graph_markdown(std::ostringstream& md, const LaneGraphOptions& o, const LaneGraphMetrics& m) {
    md << "## Lane graph\n\nCentre-line nodes every " << o.node_step_m << " m (" << m.constructed_nodes
       << " constructed, " << m.ground_truth_nodes << " ground truth), matched within " << o.match_radius_m
       << " m: " << m.matched_nodes << " pairs. TOPO: sub-graphs of " << o.topo_budget_m << " m ("
       << (o.topo_directed ? "forward" : "both ways") << ") around " << m.topo_seeds << " seeds.\n\n";
    md << "| metric | precision | recall | F1 |\n| --- | --- | --- | --- |\n";
    md << "| GEO | " << frac(m.geo.precision) << " | " << frac(m.geo.recall) << " | " << frac(m.geo.f1()) << " |\n";
    md << "| TOPO | " << frac(m.topo.precision) << " | " << frac(m.topo.recall) << " | " << frac(m.topo.f1())
       << " |\n\n";
    const RoutingMetrics& r = m.routing;
    md << "Routing: " << r.connected_pairs << " of " << r.checked_pairs
       << " ground-truth lane pairs joined by a route (" << pct(100.0 * r.connected_share()) << "; "
       << pct(100.0 * r.connected_of_mapped_share()) << " of the " << r.mapped_pairs
       << " whose lanes both have a counterpart); " << r.checked_pairs << " of " << r.ground_truth_pairs
       << " pairs checked; " << r.mapped_lanes << " of " << r.ground_truth_lanes
       << " ground-truth lanes have a counterpart. The other way round (precision): "
       << m.routing_reverse.connected_pairs << " of " << m.routing_reverse.checked_pairs
       << " constructed lane pairs joined by a route are joined in the ground truth too ("
       << pct(100.0 * m.routing_reverse.connected_share()) << ").\n\n";
}

}  // namespace

Report evaluate_maps(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                     const EvalOptions& options) {
    validate(options);
    Report r;
    r.options = options;
    r.map = map_metrics(constructed, ground_truth, options);
    r.chamfer = chamfer_scores(constructed, ground_truth, options.chamfer_thresholds_m, options.chamfer_step_m);
    return r;
}

Report evaluate_maps(const hdmap::Map& constructed, const hdmap::Map& ground_truth, const EvalOptions& options) {
    return evaluate_maps(constructed, ground_truth, options, LaneGraphOptions{});
}

Report evaluate_maps(const hdmap::Map& constructed, const hdmap::Map& ground_truth, const EvalOptions& options,
                     const LaneGraphOptions& lane_graph_options) {
    Report r = evaluate_maps(lane_polylines(constructed), lane_polylines(ground_truth), options);
    r.lane_graph_options = lane_graph_options;
    if (!constructed.lanes.empty() && !ground_truth.lanes.empty())
        r.lane_graph = lane_graph_metrics(constructed, ground_truth, lane_graph_options);
    return r;
}

nlohmann::json to_json(const Report& r) {
    json j = {{"options", options_json(r.options)}};
    j["map"] = r.map ? map_json(*r.map) : json(nullptr);
    json ch = json::array();
    for (const ChamferAt& at : r.chamfer) {
        json per_class = json::object();
        for (size_t k = 0; k < kNumClasses; ++k) per_class[name(k)] = chamfer_counts_json(at.per_class[k]);
        ch.push_back(
            {{"threshold_m", at.threshold_m}, {"per_class", per_class}, {"total", chamfer_counts_json(at.total)}});
    }
    j["chamfer"] = ch;
    j["pixel"] = r.pixel ? pixel_json(*r.pixel) : json(nullptr);
    j["lane_graph"] = r.lane_graph ? lane_graph_json(r.lane_graph_options, *r.lane_graph) : json(nullptr);
    return j;
}

std::string to_markdown(const Report& r) {
    std::ostringstream md;
    md << "# Evaluation\n\n";
    if (r.map) map_markdown(md, r.options, *r.map);
    if (!r.chamfer.empty()) chamfer_markdown(md, r.options, r.chamfer);
    if (r.pixel) pixel_markdown(md, *r.pixel);
    if (r.lane_graph) lane_graph_markdown(md, r.lane_graph_options, *r.lane_graph);
    return md.str();
}

}  // namespace host::eval
