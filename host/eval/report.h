#pragma once
// Everything one evaluation measures, and its renderings: JSON (stable snake_case keys; NaN -> null) and a
// Markdown page of tables. See docs/METRICS.md for every field.
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/eval/chamfer.h"
#include "host/eval/lane_graph.h"
#include "host/eval/map_metrics.h"
#include "host/eval/pixel.h"
#include "host/hdmap/map.h"

namespace host::eval {

struct Report {
    EvalOptions options;
    std::optional<MapMetrics> map;      // C_m, A_m, D_v, per class, confusion
    std::vector<ChamferAt> chamfer;     // one per options.chamfer_thresholds_m
    std::optional<PixelMetrics> pixel;  // set by the caller from a PixelAccumulator when lane images exist
    // GEO / TOPO / routing (docs/METRICS.md "Lane-graph metrics"): set by evaluate_maps on two Maps that both
    // have lanes.
    std::optional<LaneGraphMetrics> lane_graph;
    LaneGraphOptions lane_graph_options;
};

// Map metrics and Chamfer scores of a constructed map against a ground truth (pixel left unset).
Report evaluate_maps(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                     const EvalOptions& options = {});
// The same on the lane-class boundaries of two maps (lane_polylines). Both maps must be in the same local frame.
Report evaluate_maps(const hdmap::Map& constructed, const hdmap::Map& ground_truth, const EvalOptions& options = {});
// The same, with the lane-graph metrics' options.
Report evaluate_maps(const hdmap::Map& constructed, const hdmap::Map& ground_truth, const EvalOptions& options,
                     const LaneGraphOptions& lane_graph_options);

nlohmann::json to_json(const Report& report);
std::string to_markdown(const Report& report);

}  // namespace host::eval
