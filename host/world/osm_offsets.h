#pragma once
// How far OpenStreetMap ways lie from the true road centre lines of a lane graph: the measurement behind the
// simulated OSM error (osm_sim.h). Samples every few metres along each way, the signed lateral offset to the
// nearest true centre line running the same way, a constant shift of the whole set (what an approximate
// georeference of the imagery adds) fitted and reported apart from the residual, and lane-count agreement.
// See docs/design/world.md "Simulated OSM" and docs/benchmarks/osm-offsets.md.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "host/hdmap/aerial_lanes.h"
#include "host/world/lane_roads.h"
#include "host/world/road.h"

namespace host::world {

// One OSM way in the frame of the truth (metres).
struct MeasuredWay {
    std::int64_t way_id = 0;
    std::string highway;
    Polyline points_local;
    bool oneway = false;       // traffic only along points_local (oneway=-1 ways are turned round when read)
    std::optional<int> lanes;  // the `lanes` tag; absent when the way has none
};

// The true centre lines: whole roads (roads_from_lane_graph: what a two-way OSM way maps; two-way roads match
// either direction) and carriageways (one per direction of travel, centred on its own lanes: what each one-way
// way of a dual road maps; matched only in their direction).
struct TrueCentres {
    std::vector<CentrelineRoad> roads, carriageways;
};
TrueCentres true_centres(const hdmap::LaneGraph& graph, const LaneRoadsConfig& config = {});
// The truth of a simulated prior: its roads are their own carriageways, one-way roads keep their direction.
TrueCentres true_centres(const std::vector<CentrelineRoad>& roads);

struct OffsetConfig {
    double step_m = 2.0;          // sample spacing along each way
    double search_m = 15.0;       // no true centre line this close: the sample is unmatched
    double max_angle_deg = 30.0;  // the true line runs within this angle of the way
    double end_slack_m = 1.0;     // nearest point past a true line's end by more: unmatched (not a lateral offset)
};

struct OffsetSample {
    int way = 0;  // index into the measured ways
    Eigen::Vector2d p_local = Eigen::Vector2d::Zero();
    bool matched = false;
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // the true line's left normal at the nearest point
    double lateral_m = 0.0;                            // (way point - true point) . normal
    double rotation_deg = 0.0;                         // angle between the way and the true line
    int true_lanes = 0;  // lanes of the matched truth: the whole road (two-way way) or the carriageway (one-way)
};

// Samples every step_m along each way (the end points included) and matches each to the nearest true line.
// keep(p) says whether a sample point counts at all (e.g. inside the image); empty keeps every sample.
std::vector<OffsetSample> measure_offsets(const std::vector<MeasuredWay>& ways, const TrueCentres& truth,
                                          const OffsetConfig& config = {},
                                          const std::function<bool(const Eigen::Vector2d&)>& keep = {});

// The constant shift s (metres) of all ways that best explains the lateral offsets (least absolute deviation of
// lateral - normal . s over the matched samples, by iteratively reweighted least squares): the part of the
// offset a misregistered image gives. Zero when fewer than 10 samples matched.
Eigen::Vector2d fit_shift(const std::vector<OffsetSample>& samples);

struct OffsetStats {
    int ways = 0;  // ways measured: with samples, most of them matched (ReportConfig)
    int samples = 0, matched = 0;
    double median_m = 0.0, p90_m = 0.0, max_m = 0.0;  // |lateral| over the matched samples
    double mean_signed_m = 0.0;                       // signed lateral, mean (to the truth's left positive)
    double median_rotation_deg = 0.0;
};
struct LaneAgreement {
    int ways = 0;                                // ways with a matched sample
    int untagged = 0;                            // of those, without a lanes tag
    int agree = 0, osm_more = 0, osm_fewer = 0;  // tagged ways: the tag vs the most frequent true count along it
};
struct ClassOffsets {
    std::string highway;        // "all" for every class together
    int ways_not_in_truth = 0;  // ways with samples but too few matched: the lane graph lacks the road
    OffsetStats raw, residual;  // residual: after removing the fitted shift
    LaneAgreement lanes;
};
// Per-way figures of the residual, as the simulation draws them: a way's own offset (the median of its signed
// residuals) and how far its samples stray from it. Ways that count with at least min_way_samples matched.
struct WayOffsetStats {
    int ways = 0;
    double offset_median_m = 0.0, offset_p90_m = 0.0, offset_max_m = 0.0;  // |way offset|
    double deviation_median_m = 0.0, deviation_p90_m = 0.0;                // |sample - its way's offset|
    // The same over the samples where the truth has the way's most frequent lane count: the rest are mostly the
    // truth's own steps where a lane is added (a turn pocket moves the derived centre half a lane), not OSM's.
    double steady_deviation_median_m = 0.0, steady_deviation_p90_m = 0.0;
};
struct OffsetReport {
    Eigen::Vector2d shift_m = Eigen::Vector2d::Zero();
    std::vector<ClassOffsets> classes;  // by highway name
    ClassOffsets all;
    WayOffsetStats per_way;
};
struct ReportConfig {
    // A way counts only when this share of its samples matched: the others are roads the truth does not have
    // (the aerial-lanes graphs leave out the elevated motorways), whose few matches are other roads nearby.
    double min_way_match_share = 0.5;
    int min_way_samples = 5;  // per-way figures (WayOffsetStats) need this many matched samples
    bool fit_shift = true;    // false: no shift is fitted (samples pooled from tiles whose own shifts are removed)
};
// Everything (the shift fit included) over the samples of the ways that count.
OffsetReport report_offsets(const std::vector<MeasuredWay>& ways, const std::vector<OffsetSample>& samples,
                            const ReportConfig& config = {});

// Linear-interpolated quantile (q in [0, 1]) of unsorted values; 0 for none.
double quantile(std::vector<double> values, double q);

// The OSM ways of the given highway classes over an aerial-lanes tile, in the tile's metric frame through the
// tile's own approximate georeference (as the pipeline reads the JPEG: 111111 m per degree), cut to the tile grown
// by 200 m (host/osm's bbox cut). Throws host::osm::Error for an unreadable file or one with no such ways.
std::vector<MeasuredWay> tile_osm_ways(const std::string& osm_path, const hdmap::AerialLanesTile& tile,
                                       const std::vector<std::string>& highway_classes);
// Tile frame <-> WGS84 by that approximation.
Eigen::Vector2d tile_local(const hdmap::AerialLanesTile& tile, const geo::LatLon& p);
geo::LatLon tile_wgs84(const hdmap::AerialLanesTile& tile, const Eigen::Vector2d& p_local);

}  // namespace host::world
