#pragma once
// The report of a run: the map over the imagery (overview.png), the A_m-versus-threshold curve (am_curve.png,
// like the paper's figure), the metrics table when a ground truth is given, per-stage timings and throughput,
// and the inputs' provenance, as report.md beside the map.
#include "pipeline.h"
#include "stages.h"

#include "host/geo/geo.h"
#include "host/hdmap/map.h"
#include "host/imagery/imagery.h"

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace pipeline {

struct ReportInputs {
    const RunConfig* config = nullptr;
    const RunResult* result = nullptr;
    const host::hdmap::Map* map = nullptr;
    const host::hdmap::Map* ground_truth = nullptr;  // may be null
    host::imagery::ImagerySource* imagery = nullptr;  // may be null
    std::string lane_source;
    const RoadAccount* roads = nullptr;  // what became of the input's roads (may be null)
    const host::hdmap::Map* lanelets = nullptr;  // the lanelet map (may be null): lane-graph metrics when the
                                                 // ground truth has lanes
};

// Writes metrics.json (when a ground truth is given), overview.png, am_curve.png and report.md; returns the
// metrics JSON (null without ground truth).
nlohmann::json write_report(const std::string& out_dir, const ReportInputs& in);

}  // namespace pipeline
