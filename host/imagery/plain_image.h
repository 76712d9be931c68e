#pragma once
// A plain image (PNG, JPEG, TIFF, WebP: whatever OpenCV decodes) held in memory, georeferenced by a world file,
// by corner coordinates, by the aerial-lanes convention, or by a geotransform given in code (an in-memory mosaic).
#include "host/imagery/imagery.h"

#include <memory>
#include <string>

namespace host::imagery {

class PlainImageSource final : public ImagerySource {
public:
    // Georeferenced by a world file: 6 numbers, one a line, A (x size of a pixel), D, B (rotation terms),
    // E (y size, negative for north-up), C, F (x, y of the CENTRE of the top-left pixel). world_file empty: the
    // image's sibling <stem>.<e1><e3>w (a.png -> a.pgw, a.jpg -> a.jgw, a.tif -> a.tfw), <stem>.<ext>w, then
    // <stem>.wld. A world file has no CRS, so it is given: "EPSG:4326" (longitude, latitude) by default, or
    // "EPSG:<n>", a PROJ string or WKT.
    static PlainImageSource from_world_file(const std::string& image_path, const std::string& crs = "EPSG:4326",
                                            const std::string& world_file = {});
    // A north-up image whose outer pixel edges lie at min_xy (left, bottom) and max_xy (right, top) in crs
    // (x = longitude / easting first).
    static PlainImageSource from_corners(const std::string& image_path, const Eigen::Vector2d& min_xy,
                                         const Eigen::Vector2d& max_xy, const std::string& crs = "EPSG:4326");
    // An aerial-lanes tile (../shared/data/aerial-lanes): see aerial_lanes_geotransform.
    static PlainImageSource from_aerial_lanes(const std::string& image_path, const geo::LatLon& south_west);

    // An image already in memory: rgb is CV_8UC3 (R, G, B), gt maps its pixels to crs; name is for messages.
    PlainImageSource(cv::Mat rgb, const GeoTransform& gt, const std::string& crs, std::string name);

    ~PlainImageSource() override;
    PlainImageSource(PlainImageSource&&) noexcept;
    PlainImageSource& operator=(PlainImageSource&&) noexcept;

    std::string describe() const override;
    Bounds bounds_wgs84() const override;

    const cv::Mat& image() const;  // CV_8UC3, R, G, B
    GeoTransform geotransform() const;
    // The continuous source pixel of p (origin at the top-left corner of the top-left pixel).
    Eigen::Vector2d pixel_of(const geo::LatLon& p) const;
    // As GeoTiffSource::source_coords: where read() samples each output pixel centre (CV_64FC2).
    cv::Mat source_coords(const OutputGrid& grid) const;

private:
    ReadResult read_impl(const OutputGrid& grid, Coverage coverage) override;
    struct Impl;
    explicit PlainImageSource(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// The aerial-lanes georeferencing, exactly as the source repo (songtaohe/LaneExtraction) computes it: the image is
// north-up, row 0 at the north edge, south_west is the (lat, lon) of its south-west corner, px_per_m pixels per
// metre, m_per_deg_lat metres per degree of latitude and m_per_deg_lat * cos(south_west.lat) per degree of
// longitude; i.e. linear in (lon, lat) (EPSG:4326):
//   lon(col) = lon0 + col / (px_per_m * m_per_deg_lat * cos(lat0)),
//   lat(row) = lat0 + (height_px - row) / (px_per_m * m_per_deg_lat), with (col, row) continuous pixel coordinates.
// The 111111 m per degree is the source's approximation: true ground distances differ by up to ~0.3 %.
GeoTransform aerial_lanes_geotransform(const geo::LatLon& south_west, int height_px, double px_per_m = 8.0,
                                       double m_per_deg_lat = 111111.0);

// corner_lat_lon of an aerial-lanes sat_N_lanes.json (the south-west corner, as regions.json lists it).
geo::LatLon aerial_lanes_corner(const std::string& lanes_json_path);

}  // namespace host::imagery
