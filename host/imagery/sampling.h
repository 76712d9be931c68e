#pragma once
// Internal to host/imagery: the output-pixel -> source-pixel mapping on a control grid, and bilinear sampling of
// a source buffer with a validity mask. Shared by every source so that all of them resample the same way.
#include "host/imagery/imagery.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <functional>
#include <vector>

namespace host::imagery::detail {

// Output continuous pixel -> source continuous pixel (origin at the top-left corner of the source's top-left
// pixel, as GDAL's geotransform has it). NaN where the source cannot say (outside a projection's domain).
using PixelFn = std::function<Eigen::Vector2d(const Eigen::Vector2d& out_px)>;

// The source coordinates of every output pixel centre, exact at the nodes of a control grid and bilinear between
// them. The grid starts at kInitialStep_px and is halved until the interpolation error, measured against the exact
// mapping at the centre of every cell, is below tol_px (down to a step of 1 px, i.e. exact at every pixel).
class SourceCoords {
public:
    static constexpr int kInitialStep_px = 32;
    static constexpr double kDefaultTol_px = 0.01;

    static SourceCoords build(int width_px, int height_px, const PixelFn& fn, double tol_px = kDefaultTol_px);

    // The interpolated source coordinate of output pixel (col, row)'s centre.
    Eigen::Vector2d at(int col, int row) const;
    int step_px() const { return step_px_; }
    double measured_error_px() const { return measured_error_px_; }
    int width_px() const { return width_px_; }
    int height_px() const { return height_px_; }
    // The box of all pixel centres' source coordinates (bilinear values stay inside their cell's node values).
    // Empty (min > max) when no node is finite.
    Eigen::Vector2d min() const { return min_; }
    Eigen::Vector2d max() const { return max_; }
    bool all_finite() const { return all_finite_; }
    // The smaller singular value of d(source px)/d(output px) across the grid: how many source pixels one output
    // pixel spans in its finest direction (picks GeoTIFF overviews).
    double min_scale() const;

    // Maps for cv::remap (CV_32FC1): index = s * scale - offset - 0.5, where s is the source coordinate; the
    // -0.5 turns corner-origin coordinates into OpenCV's centre-origin indices. Non-finite s gives -1e6.
    void fill_remap(const Eigen::Vector2d& scale, const Eigen::Vector2d& offset, cv::Mat& map_x, cv::Mat& map_y) const;

private:
    int width_px_ = 0, height_px_ = 0, step_px_ = 1;
    double measured_error_px_ = 0.0;
    std::vector<double> node_u_, node_v_;  // node positions (pixel centres) along columns and rows
    std::vector<Eigen::Vector2d> nodes_;   // source coordinates, row-major (node_v_.size() x node_u_.size())
    Eigen::Vector2d min_, max_;
    bool all_finite_ = true;
};

// The box of source pixels that bilinear sampling at coords (scaled by scale: a resolution level) touches,
// clipped to a raster of size_px. Empty when it misses the raster.
cv::Rect sample_window(const SourceCoords& coords, const Eigen::Vector2d& scale, const cv::Size& size_px);

// Requests coarser than the data by rest_factor >= 2 (after any overview) would alias under bilinear sampling:
// the window is box-averaged by decimation(rest_factor) = floor(rest_factor) first (1 when below 2), to
// decimated_size(window). The average is exact for the window's pixels and keeps the mapping linear.
// The window grows by `decimation` pixels on each side (clipped to the raster) so that the boxes around the
// outermost sample positions are whole, not cut at the window's edge.
int decimation(double rest_factor);
cv::Rect decimation_window(const cv::Rect& window, int decimation, const cv::Size& raster_px);
cv::Size decimated_size(const cv::Size& window, int decimation);

// The buffer a read samples from is bounded: at most kMaxBufferSide_px on a side (cv::remap needs sides below
// SHRT_MAX, 32767; output grids reach 32768 px, whose full-resolution reads are then averaged by 2) and
// kMaxBuffer_px pixels or four times the output's, whichever is larger. A sheared or hostile
// georeference can make the source window of a 16 x 16 px request span the whole raster at a decimation chosen
// by its smallest scale (found by tests/fuzz, fuzz_geotiff: a 1.46 GB buffer, and remap's assertion). Such a
// read is averaged coarser instead: the smallest decimation >= `decimation` whose grown window fits.
constexpr int kMaxBufferSide_px = 32000;
constexpr double kMaxBuffer_px = 32e6;
int bounded_decimation(const cv::Rect& needed, int decimation, const cv::Size& raster_px, const cv::Size& output_px);

// Bilinear sampling of src (CV_8UC1 or CV_8UC3) at the remap maps; valid (CV_8UC1, 0 = no data, may be empty)
// marks pixels without imagery. An output pixel is missing when its centre lies outside src (beyond the half
// pixel that BORDER_REPLICATE covers) or its nearest source pixel is invalid.
struct Sampled {
    cv::Mat image;
    cv::Mat valid;  // CV_8UC1, 255 where the output pixel has imagery, 0 where it is missing
    long outside_px = 0;
    long no_data_px = 0;
};
Sampled sample_bilinear(const cv::Mat& src, const cv::Mat& valid, const cv::Mat& map_x, const cv::Mat& map_y);

// "n of N output pixels ..." reasons for a read with missing pixels; empty when nothing is missing.
std::string missing_reason(const Sampled& s, const std::string& what);

// The ReadResult of a sampled read under a coverage policy: grey replicated to RGB; with missing pixels either
// missing (kComplete, or kPartial with nothing left) or the image with its valid mask and missing pixels 0.
// extra_reason (e.g. the names of missing slippy tiles) leads the reason.
ReadResult finish(Sampled s, Coverage coverage, const std::string& what, int level,
                  const std::string& extra_reason = {});

// Guards a grid against nonsense sizes before anything is allocated.
void check_grid(const OutputGrid& grid);
// The source pixel position of every output pixel, as a CV_64FC2 matrix (what source_coords() returns).
cv::Mat coords_matrix(const SourceCoords& coords, int width_px, int height_px);

}  // namespace host::imagery::detail
