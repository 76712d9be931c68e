#pragma once
// The report of a run: the map over the imagery (overview.png), the A_m-versus-threshold curve (am_curve.png,
// like the paper's figure), the metrics table when a ground truth is given, per-stage timings and throughput,
// and the inputs' provenance, as report.md beside the map. Scoring and writing are two stages.
#include "pipeline.h"
#include "stages.h"

#include "host/geo/geo.h"
#include "host/eval/map_metrics.h"
#include "host/hdmap/map.h"
#include "host/imagery/imagery.h"

#include <nlohmann/json.hpp>
#include <filesystem>
#include <optional>
#include <string>

namespace pipeline {

struct ReportInputs {
    const RunConfig* config = nullptr;
    const RunResult* result = nullptr;
    const host::hdmap::Map* map = nullptr;
    const host::hdmap::Map* ground_truth = nullptr;   // may be null
    host::imagery::ImagerySource* imagery = nullptr;  // may be null
    std::string lane_source;
    const RoadAccount* roads = nullptr;            // what became of the input's roads (may be null)
    const host::hdmap::Map* lanelets = nullptr;    // the lanelet map (may be null): lane-graph metrics when the
                                                   // ground truth has lanes
    host::eval::EdgeMatching* matching = nullptr;  // when given (and a ground truth is): receives the edge matching
                                                   // the metrics were scored on (the viewer's unmatched edges)
};

// The map scored against the ground truth (when given): writes metrics.json and am_curve.png and returns the
// metrics JSON (null without ground truth) and their markdown.
struct Scores {
    nlohmann::json metrics = nullptr;
    std::string markdown;
};
Scores score_run(const std::string& out_dir, const ReportInputs& in);

// Writes overview.png and report.md (the scores' tables in it).
void write_report(const std::string& out_dir, const ReportInputs& in, const Scores& scores);

// The imagery sampled on grid, dark grey where it has none: the overview's background and the viewer's base
// layer. nullopt when no pixel of the grid has imagery.
std::optional<cv::Mat> read_imagery_rgb(host::imagery::ImagerySource& imagery, const host::imagery::OutputGrid& grid);
// An RGB image written atomically as PNG or JPEG (by the path's extension).
void write_image_atomic(const std::filesystem::path& path, const cv::Mat& rgb);

}  // namespace pipeline
