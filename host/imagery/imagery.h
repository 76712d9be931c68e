#pragma once
// Georeferenced imagery for the tiler: one interface, several real sources (GeoTIFF through GDAL, slippy-map tile
// directories, plain images with a world file or corner coordinates), each resampled with OpenCV onto an output
// grid given in WGS84, normally a north-up rectangle of the region's local frame at 0.25 m/px.
// See docs/design/imagery.md. GDAL is used only inside host/imagery and never appears in its public headers.
#include "host/geo/geo.h"
#include "host/geo/tile.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace host::imagery {

// Bad input (missing file, not an image, no georeferencing, unknown CRS): a one-line message naming the file.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

inline constexpr double kDefaultGsd_m_per_px = 0.25;  // the paper's 256 px x 0.25 m = 64 m tiles

// The largest images opened, checked against the size a file's header claims before anything of that size is
// allocated (a corrupt or hostile header is an Error, not an out-of-memory abort). A plain image is decoded whole:
// 2^28 px is 805 MB as RGB (aerial-lanes tiles are 2^24). A GeoTIFF is read by windows, so only its sampling sets
// a bound: 10^11 px is a 30 cm orthophoto of 95 km x 95 km.
inline constexpr double kMaxPlainImage_px = 268435456.0;
inline constexpr double kMaxRaster_px = 1e11;
// GDAL reads a GeoTIFF by whole blocks (tiles or strips): 256 MB is an untiled 9000 x 9000 px RGB image in one strip.
inline constexpr double kMaxBlock_bytes = 268435456.0;

// An affine pixel -> CRS mapping in GDAL's order: x = g[0] + col * g[1] + row * g[2],
// y = g[3] + col * g[4] + row * g[5], with (col, row) = (0, 0) the top-left corner of the top-left pixel.
using GeoTransform = std::array<double, 6>;

// A WGS84 box in degrees.
struct Bounds {
    double min_lat_deg = 0.0;
    double min_lon_deg = 0.0;
    double max_lat_deg = 0.0;
    double max_lon_deg = 0.0;

    bool contains(const geo::LatLon& p) const {
        return p.lat_deg >= min_lat_deg && p.lat_deg <= max_lat_deg && p.lon_deg >= min_lon_deg &&
               p.lon_deg <= max_lon_deg;
    }
    bool intersects(const Bounds& o) const {
        return o.min_lat_deg <= max_lat_deg && o.max_lat_deg >= min_lat_deg && o.min_lon_deg <= max_lon_deg &&
               o.max_lon_deg >= min_lon_deg;
    }
};

// What a source is asked to produce: width_px x height_px pixels whose centre (col + 0.5, row + 0.5), in
// continuous pixel coordinates (origin at the top-left corner of the top-left pixel), lies at
// to_wgs84({col + 0.5, row + 0.5}). to_wgs84 must be smooth: sources evaluate it on a control grid and
// interpolate (docs/design/imagery.md "Resampling"). gsd_m_per_px is the ground size of one output pixel near the
// grid's centre; sources use it to pick a zoom level.
struct OutputGrid {
    int width_px = 256;
    int height_px = 256;
    double gsd_m_per_px = kDefaultGsd_m_per_px;
    std::function<geo::LatLon(const Eigen::Vector2d& px)> to_wgs84;

    // The north-up (local +y up, +x right) rectangle [x0, x0 + w * gsd] x [y1 - h * gsd, y1] of the local frame,
    // top_left_local = (x0, y1).
    static OutputGrid local_rect(const geo::LocalFrame& frame, const Eigen::Vector2d& top_left_local,
                                 double gsd_m_per_px, int width_px, int height_px);
    // A network tile of any heading (heading_rad = 0 is north-up), pixel for pixel as geo::TileGeometry defines it.
    static OutputGrid local_tile(const geo::LocalFrame& frame, const geo::TileGeometry& tile);
    // The 256 x 256 Web Mercator slippy tile (zoom, x, y).
    static OutputGrid web_mercator_tile(int zoom, int x, int y);
};

// How a read treats output pixels without imagery (outside the source, no data, a missing slippy tile).
enum class Coverage {
    kComplete,  // any such pixel makes the whole read missing (the tiler's policy: skip and report the tile)
    kPartial,   // the read succeeds when some pixel has imagery; `valid` marks which, the others are 0
};

// The outcome of one read: an image, or the reason there is none. Missing imagery is never filled in silently.
struct ReadResult {
    std::optional<cv::Mat> image;  // CV_8UC3 in R, G, B order, height_px x width_px; absent when not covered
    // Why image is absent; for a Coverage::kPartial read with gaps, what is missing. Empty when complete.
    std::string reason;
    // Which resolution level served the read: GeoTIFF 0 = full resolution, k = the k-th overview;
    // slippy directory: the zoom; plain image: 0.
    int level = 0;
    // Coverage::kPartial reads only: CV_8UC1, 255 where the image has imagery, 0 where it has none (and the
    // image is 0). Empty when every pixel has imagery.
    cv::Mat valid;

    explicit operator bool() const { return image.has_value(); }
    static ReadResult missing(std::string why, int level = 0) { return {std::nullopt, std::move(why), level, {}}; }
};

// A source of georeferenced imagery. Reads on one source are serialized by an internal mutex, so a source may be
// shared between threads; for parallel reads give each thread its own source.
class ImagerySource {
public:
    ImagerySource() = default;
    ImagerySource(const ImagerySource&) = delete;
    ImagerySource& operator=(const ImagerySource&) = delete;
    virtual ~ImagerySource() = default;

    // One line: the kind of source, the file or folder, its size and CRS.
    virtual std::string describe() const = 0;
    // The source's footprint in WGS84 (the box around its outline).
    virtual Bounds bounds_wgs84() const = 0;
    // Samples the grid (bilinear). ReadResult::missing with a reason when any output pixel lacks imagery.
    ReadResult read(const OutputGrid& grid) { return read_impl(grid, Coverage::kComplete); }
    // Samples the grid, keeping what is there: for mosaics of a region and debug pictures, where a source that
    // covers part of the area is still useful. Missing only when no output pixel has imagery.
    ReadResult read_partial(const OutputGrid& grid) { return read_impl(grid, Coverage::kPartial); }

    // The north-up local-frame rectangle with top-left corner top_left_local (see OutputGrid::local_rect).
    ReadResult read_local(const geo::LocalFrame& frame, const Eigen::Vector2d& top_left_local,
                          double gsd_m_per_px = kDefaultGsd_m_per_px, int width_px = 256, int height_px = 256) {
        return read(OutputGrid::local_rect(frame, top_left_local, gsd_m_per_px, width_px, height_px));
    }
    ReadResult read_tile(const geo::LocalFrame& frame, const geo::TileGeometry& tile) {
        return read(OutputGrid::local_tile(frame, tile));
    }

protected:
    ImagerySource(ImagerySource&&) = default;
    ImagerySource& operator=(ImagerySource&&) = default;
    // What each source implements (read and read_partial call it).
    virtual ReadResult read_impl(const OutputGrid& grid, Coverage coverage) = 0;
};

}  // namespace host::imagery
