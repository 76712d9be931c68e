#pragma once
// Roads in the region's local metric frame, sampled every 1 m, with a spatial index for mask drawing.
// See docs/design/inputs-osm-tiling.md "Road sampling" and "Road width".
#include "host/geo/geo.h"
#include "host/osm/osm.h"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace host::tiling {

// The root exception of host/tiling.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Carriageway width in metres per highway class, used when a way has neither `width` nor a lane count.
std::map<std::string, double> default_class_widths_m();

struct RoadWidthConfig {
    double lane_width_m = 3.5;  // `lanes` x this when there is no `width` tag
    std::map<std::string, double> class_width_m = default_class_widths_m();
    double unknown_class_width_m = 6.0;  // a class missing from the table
};

// width tag, else lanes (or lanes:forward + lanes:backward) x lane_width_m, else the class table. Metres.
double road_width_m(const osm::Road& road, const RoadWidthConfig& config);

// One road as a polyline in the local frame (x east, y north, metres) with its samples every spacing_m.
struct LocalRoad {
    std::int64_t way_id = 0;
    std::vector<Eigen::Vector2d> points_local;  // the polyline's vertices (consecutive duplicates removed)
    double width_m = 0.0;                       // carriageway width, without the mask margin
    // Samples at arc length s_k = k * spacing_m, k = 0 .. floor(L / spacing_m), plus the end point when the
    // remainder exceeds 1 mm: all gaps are exactly spacing_m along the road except the last, which is shorter.
    std::vector<Eigen::Vector2d> samples_local;
    std::vector<double> samples_s_m;
    double length_m = 0.0;

    // The point at arc length s_m (clamped to [0, length_m]), interpolated on the polyline.
    Eigen::Vector2d point_at(double s_m) const;
};

// Resamples a polyline every spacing_m as LocalRoad::samples_local describes. Throws Error for spacing_m <= 0.
void sample_road(LocalRoad& road, double spacing_m);

// A uniform grid over road segments: which segments may touch a query box. Cells hold (road, segment) pairs.
class SegmentIndex {
public:
    struct SegmentRef {
        std::uint32_t road = 0;
        std::uint32_t segment = 0;  // the segment from points_local[segment] to points_local[segment + 1]
    };
    SegmentIndex() = default;
    // pad_m grows every segment's box (half the widest mask), so a query with the tile's box finds all the
    // segments whose mask band can reach into it.
    SegmentIndex(const std::vector<LocalRoad>& roads, double cell_m, double pad_m);
    // Segments whose padded box meets [min, max], each once, sorted by (road, segment).
    std::vector<SegmentRef> query(const Eigen::Vector2d& min_local, const Eigen::Vector2d& max_local) const;

private:
    double cell_m_ = 32.0;
    Eigen::Vector2i origin_cell_ = Eigen::Vector2i::Zero();
    int cols_ = 0, rows_ = 0;
    std::vector<std::uint32_t> cell_start_;  // CSR layout: cell c holds refs_[cell_start_[c] .. cell_start_[c+1])
    std::vector<SegmentRef> refs_;
};

struct NetworkConfig {
    double sample_spacing_m = 1.0;  // the paper's 1 m road points
    RoadWidthConfig widths;
};

// The roads of a region in its local frame, sampled and indexed.
struct RoadNetwork {
    geo::LocalFrame frame;
    std::vector<LocalRoad> roads;
    SegmentIndex index;  // padded by the widest road's half-width + max_margin_m
};

// Projects the OSM roads into `frame`, samples them, computes widths and builds the segment index.
// max_margin_m is the largest mask margin that will be used with this network (it pads the index).
RoadNetwork make_road_network(const std::vector<osm::Road>& roads, const geo::LocalFrame& frame,
                              const NetworkConfig& config = {}, double max_margin_m = 5.0);
// The same from roads already in the local frame (tests, synthetic inputs). Samples them and builds the index.
RoadNetwork make_road_network(std::vector<LocalRoad> roads, const geo::LocalFrame& frame, double sample_spacing_m = 1.0,
                              double max_margin_m = 5.0);

}  // namespace host::tiling
