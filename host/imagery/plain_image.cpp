#include "host/imagery/plain_image.h"

#include "host/imagery/georef.h"
#include "host/imagery/image_io.h"
#include "host/imagery/sampling.h"

#include <gdal_priv.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

namespace host::imagery {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Refuses an image whose header claims more than kMaxPlainImage_px before OpenCV decodes (allocates) it. GDAL reads
// the header only (PNG IHDR, JPEG SOF, TIFF IFD). A file whose header GDAL cannot read is refused too: OpenCV's
// readers trust more (a TIFF with a negative strip offset got 2.7 GB allocated for the 906 Mpx it claimed, under
// OpenCV's own 2^30 px limit; found by fuzz_image), and GDAL reads every format a plain image comes in (PNG, JPEG,
// TIFF, GIF, BMP, WebP, JPEG 2000, PNM).
void check_claimed_size(const std::string& path) {
    detail::gdal_init();
    detail::QuietGdalErrors quiet;
    struct Close {
        void operator()(GDALDataset* d) const { GDALClose(d); }
    };
    // The image drivers only (detail::kImageDrivers: some of GDAL's others allocate what a hostile header claims).
    const std::unique_ptr<GDALDataset, Close> ds(
        GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, detail::kImageDrivers));
    if (!ds)
        throw Error(path +
                    ": not an image: its header does not read as PNG, JPEG, TIFF, GIF, BMP, WebP, JPEG 2000 or "
                    "PNM (corrupt?)");
    const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
    if (double(w) * h > kMaxPlainImage_px) {
        throw Error(
            path + ": the header claims " + std::to_string(w) + " x " + std::to_string(h) +
            " px, more than the 268435456 px a plain image may have (corrupt? a large one: make it a tiled GeoTIFF)");
    }
}

detail::Decoded load(const std::string& path) {
    if (!std::filesystem::is_regular_file(path)) throw Error(path + ": file not found");
    check_claimed_size(path);
    detail::Decoded d;
    if (!detail::decode_image(path, d)) throw Error(path + ": not an image OpenCV can decode");
    return d;
}

std::string find_world_file(const std::string& image_path) {
    const std::filesystem::path p(image_path);
    std::string ext = p.extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    std::vector<std::string> exts;
    if (ext.size() >= 2) exts.push_back(std::string{ext.front(), ext.back(), 'w'});
    if (!ext.empty()) exts.push_back(ext + "w");
    exts.push_back("wld");
    std::string tried;
    for (const std::string& e : exts) {
        std::string upper = e;
        for (char& c : upper) c = char(std::toupper(static_cast<unsigned char>(c)));
        for (const std::string& candidate : {e, upper}) {
            std::filesystem::path wf = p;
            wf.replace_extension(candidate);
            if (std::filesystem::is_regular_file(wf)) return wf.string();
            if (candidate == e) tried += (tried.empty() ? "" : ", ") + wf.filename().string();
        }
    }
    throw Error(image_path + ": no world file (tried " + tried + ")");
}

GeoTransform read_world_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open world file");
    std::vector<double> v;
    std::string token;
    while (in >> token) {
        std::size_t used = 0;
        double x = 0.0;
        try {
            x = std::stod(token, &used);
        } catch (const std::exception&) { used = 0; }
        if (used != token.size() || !std::isfinite(x))
            throw Error(path + ": not a world file (\"" + token + "\" is not a number)");
        v.push_back(x);
    }
    if (v.size() != 6) throw Error(path + ": a world file has 6 numbers, this one has " + std::to_string(v.size()));
    const double a = v[0], d = v[1], b = v[2], e = v[3], c = v[4], f = v[5];
    // The world file gives the centre of the top-left pixel; GDAL's geotransform its outer corner.
    return {c - 0.5 * a - 0.5 * b, a, b, f - 0.5 * d - 0.5 * e, d, e};
}

}  // namespace

struct PlainImageSource::Impl {
    std::string name;
    cv::Mat rgb, valid;
    std::unique_ptr<detail::GeoReference> georef;
    Bounds bounds;
    mutable std::mutex mutex;

    Impl(detail::Decoded d, const GeoTransform& gt, const std::string& crs, std::string name_in)
        : name(std::move(name_in)), rgb(std::move(d.rgb)), valid(std::move(d.valid)) {
        if (rgb.empty() || rgb.type() != CV_8UC3) throw Error(name + ": the image must be CV_8UC3 RGB");
        georef = std::make_unique<detail::GeoReference>(detail::parse_crs(crs, name), gt, name);
        bounds = georef->footprint(rgb.cols, rgb.rows);
    }
    detail::SourceCoords coords(const OutputGrid& grid) const {
        return detail::SourceCoords::build(grid.width_px, grid.height_px, [&](const Eigen::Vector2d& px) {
            return georef->pixel_of(grid.to_wgs84(px));
        });
    }
};

PlainImageSource::PlainImageSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

PlainImageSource::PlainImageSource(cv::Mat rgb, const GeoTransform& gt, const std::string& crs, std::string name)
    : impl_(std::make_unique<Impl>(detail::Decoded{std::move(rgb), {}}, gt, crs, std::move(name))) {}

PlainImageSource PlainImageSource::from_world_file(const std::string& image_path, const std::string& crs,
                                                   const std::string& world_file) {
    const std::string wf = world_file.empty() ? find_world_file(image_path) : world_file;
    if (!std::filesystem::is_regular_file(wf)) throw Error(wf + ": world file not found");
    const GeoTransform gt = read_world_file(wf);
    return PlainImageSource(std::make_unique<Impl>(load(image_path), gt, crs, image_path));
}

PlainImageSource PlainImageSource::from_corners(const std::string& image_path, const Eigen::Vector2d& min_xy,
                                                const Eigen::Vector2d& max_xy, const std::string& crs) {
    detail::Decoded d = load(image_path);
    if (!(max_xy.x() > min_xy.x() && max_xy.y() > min_xy.y()))
        throw Error(image_path + ": corner coordinates must have max > min in x and y");
    const GeoTransform gt = {min_xy.x(), (max_xy.x() - min_xy.x()) / d.rgb.cols, 0.0, max_xy.y(),
                             0.0,        -(max_xy.y() - min_xy.y()) / d.rgb.rows};
    return PlainImageSource(std::make_unique<Impl>(std::move(d), gt, crs, image_path));
}

PlainImageSource PlainImageSource::from_aerial_lanes(const std::string& image_path, const geo::LatLon& south_west) {
    detail::Decoded d = load(image_path);
    const GeoTransform gt = aerial_lanes_geotransform(south_west, d.rgb.rows);
    return PlainImageSource(std::make_unique<Impl>(std::move(d), gt, "EPSG:4326", image_path));
}

PlainImageSource::~PlainImageSource() = default;
PlainImageSource::PlainImageSource(PlainImageSource&&) noexcept = default;
PlainImageSource& PlainImageSource::operator=(PlainImageSource&&) noexcept = default;

std::string PlainImageSource::describe() const {
    std::ostringstream os;
    os << "image " << impl_->name << ": " << impl_->rgb.cols << " x " << impl_->rgb.rows << " px"
       << (impl_->valid.empty() ? "" : " + alpha") << ", " << impl_->georef->crs_label();
    return os.str();
}

Bounds PlainImageSource::bounds_wgs84() const { return impl_->bounds; }
const cv::Mat& PlainImageSource::image() const { return impl_->rgb; }
GeoTransform PlainImageSource::geotransform() const { return impl_->georef->geotransform(); }

Eigen::Vector2d PlainImageSource::pixel_of(const geo::LatLon& p) const {
    std::lock_guard lock(impl_->mutex);
    return impl_->georef->pixel_of(p);
}

cv::Mat PlainImageSource::source_coords(const OutputGrid& grid) const {
    detail::check_grid(grid);
    std::lock_guard lock(impl_->mutex);
    const detail::SourceCoords sc = impl_->coords(grid);
    return detail::coords_matrix(sc, grid.width_px, grid.height_px);
}

ReadResult PlainImageSource::read_impl(const OutputGrid& grid, Coverage coverage) {
    detail::check_grid(grid);
    std::lock_guard lock(impl_->mutex);
    const detail::SourceCoords sc = impl_->coords(grid);
    const Eigen::Vector2d unit(1.0, 1.0);
    const cv::Rect needed = detail::sample_window(sc, unit, impl_->rgb.size());
    if (needed.empty()) return ReadResult::missing(impl_->name + ": the request lies outside the image");
    const int decim = detail::bounded_decimation(needed, detail::decimation(sc.min_scale()), impl_->rgb.size(),
                                                 {grid.width_px, grid.height_px});
    const cv::Rect win = detail::decimation_window(needed, decim, impl_->rgb.size());
    // Sampling a view of the window keeps the outside test (against the view's size) exact at the image edges.
    cv::Mat pixels = impl_->rgb(win), valid = impl_->valid.empty() ? cv::Mat() : impl_->valid(win);
    const cv::Size buffer_px = detail::decimated_size(win.size(), decim);
    const Eigen::Vector2d k(double(buffer_px.width) / win.width, double(buffer_px.height) / win.height);
    if (decim > 1) {
        cv::resize(pixels, pixels, buffer_px, 0.0, 0.0, cv::INTER_AREA);
        if (!valid.empty()) {
            cv::resize(valid, valid, buffer_px, 0.0, 0.0, cv::INTER_AREA);
            cv::threshold(valid, valid, 254, 255, cv::THRESH_BINARY);  // any pixel without data taints its box
        }
    }
    cv::Mat map_x, map_y;
    sc.fill_remap(k, Eigen::Vector2d(win.x * k.x(), win.y * k.y()), map_x, map_y);
    return detail::finish(detail::sample_bilinear(pixels, valid, map_x, map_y), coverage, impl_->name, 0);
}

GeoTransform aerial_lanes_geotransform(const geo::LatLon& south_west, int height_px, double px_per_m,
                                       double m_per_deg_lat) {
    const double deg_lat_per_px = 1.0 / (px_per_m * m_per_deg_lat);
    const double deg_lon_per_px = deg_lat_per_px / std::cos(south_west.lat_deg * kPi / 180.0);
    return {south_west.lon_deg, deg_lon_per_px, 0.0, south_west.lat_deg + height_px * deg_lat_per_px, 0.0,
            -deg_lat_per_px};
}

geo::LatLon aerial_lanes_corner(const std::string& lanes_json_path) {
    std::ifstream in(lanes_json_path);
    if (!in) throw Error(lanes_json_path + ": file not found");
    try {
        const nlohmann::json j = nlohmann::json::parse(in);
        const auto& c = j.at("corner_lat_lon");
        return {c.at(0).get<double>(), c.at(1).get<double>()};
    } catch (const nlohmann::json::exception& e) {
        throw Error(lanes_json_path + ": no corner_lat_lon [lat, lon] (" + e.what() + ")");
    }
}

}  // namespace host::imagery
