#pragma once
// Training samples for the lane network from rendered tiles: the masked RGB tile, its 3-channel lane label,
// the road-shape coefficients and the lane count, with whole maps held out for validation.
// Format (docs/design/world.md "Dataset"): <dir>/<split>/<id>.rgb.png, <id>.lanes.png (0/255; R white broken,
// G white solid, B yellow), <id>.json {"coeffs": [c0, c1, c2], "lanes": n, ...}; <dir>/manifest.json; for sources
// with an ignore map also <id>.ignore.png (8-bit gray, 0/255: pixels the loss and the metrics skip, all classes;
// RGB like the labels, one channel per class, where the source has unscored classes).
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/map.h"
#include "host/tiling/raster.h"
#include "host/world/osm_sim.h"
#include "host/world/render.h"
#include "host/world/road.h"
#include "host/world/scene.h"

namespace host::world {

struct DatasetSource {
    std::string name;  // "karlsruhe", "town-3", ...
    hdmap::Map map;
    std::vector<Polygon> extra_surface;
    std::vector<CentrelineRoad> roads;       // true centre lines; OSM error is simulated on top
    std::vector<Eigen::Vector2d> junctions;  // shared road ends (towns); empty for roads from lane graphs
    bool validation = false;                 // the whole map goes to split "val"
    // Real imagery instead of the renderer (aerial-lanes tiles): RGB at the dataset's GSD, and the affine map
    // from the map's local metres to that image's continuous pixel coordinates (2x3).
    cv::Mat image;
    Eigen::Matrix<double, 2, 3> local_to_image = Eigen::Matrix<double, 2, 3>::Zero();
    bool is_aerial() const { return !image.empty(); }
    // Boundaries whose pixels are unknown rather than lane or background (the derived outer edges of an aerial
    // tile, painted or a bare kerb): rasterized like labels, dilated, written as <id>.ignore.png. Empty: none.
    hdmap::Map ignore_map;
    // Classes (bit c: 0 white broken, 1 white solid, 2 yellow) this source's labels cannot tell: not scored
    // anywhere on its tiles. The aerial derivation labels white solid only as outer edges, so where those are
    // ignored it never says "solid" - and "not solid" would be wrong too (docs/design/training.md).
    std::uint8_t unscored_classes = 0;
    // Indices into map.boundaries painted in the image but neither labelled nor scored: their pixels (dilated by
    // ignore_dilate_px, less the pixels of the other labels) join <id>.ignore.png. Set by unscore_lane_kinds.
    std::vector<int> unlabelled_boundaries;
    bool has_ignore() const {
        return !ignore_map.boundaries.empty() || unscored_classes != 0 || !unlabelled_boundaries.empty();
    }
};

struct DatasetConfig {
    int tiles = 100;  // in all; validation gets val_share of them when a source is held out
    double val_share = 0.15;
    std::uint64_t seed = 1;
    int tile_px = 256;
    double gsd_m_per_px = 0.25;
    tiling::MaskConfig mask;
    OsmErrorConfig osm;         // seed derived per source
    VariationRanges variation;  // per tile
    double heading_half_window_m = 8.0;
    // Share of the training samples cut from real imagery sources (when there are both kinds); < 0: by road
    // length like every other source.
    double aerial_share = -1.0;
    // Label pixels outside the road mask show lanes the network cannot see (its input is black there: roads
    // the simulated OSM lost, lanes beyond the OSM road width). Dropped by default; `true` keeps them (the
    // shipped model's training set was written that way, docs/MODEL.md).
    bool keep_labels_outside_mask = false;
    // The ignore mask (sources with an ignore_map) is the rasterized ignore boundaries dilated by this many
    // pixels (Chebyshev): derivation error (an outer edge is put 1.75 m beside the centre line) and the
    // trainer's label dilation.
    int ignore_dilate_px = 2;
    // Rendered sources: SceneConfig::surface_gap_close_m.
    double surface_gap_close_m = SceneConfig{}.surface_gap_close_m;
    // Rendered sources: SceneConfig::vehicle_free_lane_kinds (bike lanes get no cars).
    std::vector<std::string> vehicle_free_lane_kinds = SceneConfig{}.vehicle_free_lane_kinds;
    // Rendered training sources (neither held out nor real imagery): this share of the white broken lines is
    // painted and labelled yellow broken instead, line by line. In the real maps yellow is solid or double and
    // sits where white never does, so a network learns the place, not the colour, and calls the dashed yellow
    // between lanes of the Argoverse Austin map white (docs/MODEL.md "Diagnosis (session 11)"). 0: off.
    double broken_to_yellow_share = 0.0;
};

struct DatasetReport {
    int train = 0, val = 0;
    std::map<std::string, int> per_source;
};

// The source of a real HD map without OSM: roads from its lane centre lines (roads_from_lane_graph).
DatasetSource source_from_map(const std::string& name, hdmap::Map map);

// A real aerial-lanes tile (../shared/data/aerial-lanes/sat_N_lanes.json + its JPEG): derived lane boundaries as
// labels (hdmap::aerial_lanes_map), roads from its lane centre lines, the image resampled to gsd_m_per_px.
// ignore_outer_edges: the labels leave the outer edges out and they become the source's ignore_map instead
// (derivation.outer_edges is then not used); unscored_classes: see DatasetSource. Throws hdmap::Error / Error
// naming the file.
DatasetSource source_from_aerial_lanes(const std::string& name, const std::string& lanes_json_path,
                                       double gsd_m_per_px = 0.25, const hdmap::BoundaryDerivation& derivation = {},
                                       bool ignore_outer_edges = false, std::uint8_t unscored_classes = 0);

// Marks as unlabelled (DatasetSource::unlabelled_boundaries) every boundary that bounds lanes of the given
// source kinds (Lane::kind, e.g. AV2 "BIKE", Lanelet2 "bicycle_lane") and no lane of another kind. Returns how
// many. Why: the network maps the lanes of the road OSM describes; a two-way cycle track's centre line is not
// one of them, and the Argoverse Austin map's yellow is almost all such lines (docs/MODEL.md, session 11).
int unscore_lane_kinds(DatasetSource& src, const std::vector<std::string>& kinds);

// A copy of the map with each white broken line turned yellow broken with probability share (its own draw from
// seed, in boundary order); every other boundary as it was.
hdmap::Map recolour_broken_lines(const hdmap::Map& map, double share, std::uint64_t seed);

// Every source may be held out (a validation-only dataset); then all samples go to "val".
DatasetReport write_dataset(const std::vector<DatasetSource>& sources, const DatasetConfig& config,
                            const std::string& dir);

}  // namespace host::world
