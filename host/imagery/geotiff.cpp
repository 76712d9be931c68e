#include "host/imagery/geotiff.h"

#include "host/imagery/georef.h"
#include "host/imagery/sampling.h"

#include <cpl_conv.h>
#include <gdal_priv.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>

namespace host::imagery {
namespace {

constexpr int kStretchSample_px = 512;

// R, G, B by colour interpretation, else bands 1-3, else the grey band.
std::vector<int> pick_bands(GDALDataset& ds, const std::string& path) {
    int red = 0, green = 0, blue = 0, grey = 0;
    for (int i = 1; i <= ds.GetRasterCount(); ++i) {
        switch (ds.GetRasterBand(i)->GetColorInterpretation()) {
            case GCI_RedBand: red = red ? red : i; break;
            case GCI_GreenBand: green = green ? green : i; break;
            case GCI_BlueBand: blue = blue ? blue : i; break;
            case GCI_GrayIndex: grey = grey ? grey : i; break;
            case GCI_PaletteIndex:
                throw Error(path + ": paletted rasters are not supported (expand with gdal_translate -expand rgb)");
            default: break;
        }
    }
    if (red && green && blue) return {red, green, blue};
    if (ds.GetRasterCount() >= 3 && !grey) return {1, 2, 3};
    return {grey ? grey : 1};
}

// The 0.5 / 99.5 percentiles of the colour samples of a decimated read of the whole raster.
std::pair<double, double> auto_stretch(GDALDataset& ds, std::vector<int> bands, const std::string& path) {
    const int w = ds.GetRasterXSize(), h = ds.GetRasterYSize();
    const double f = std::max(1.0, double(std::max(w, h)) / kStretchSample_px);
    const int bw = std::max(1, int(w / f)), bh = std::max(1, int(h / f));
    std::vector<float> v(std::size_t(bw) * bh * bands.size());
    if (ds.RasterIO(GF_Read, 0, 0, w, h, v.data(), bw, bh, GDT_Float32, int(bands.size()), bands.data(), 0, 0, 0,
                    nullptr) != CE_None)
        throw Error(path + ": read failed (" + detail::QuietGdalErrors::last() + ")");
    int has_nodata = 0;
    const double nodata = ds.GetRasterBand(bands[0])->GetNoDataValue(&has_nodata);
    if (has_nodata) v.erase(std::remove(v.begin(), v.end(), float(nodata)), v.end());
    v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return {0.0, 255.0};
    const auto pct = [&](double p) {
        auto it = v.begin() + std::ptrdiff_t(p * double(v.size() - 1));
        std::nth_element(v.begin(), it, v.end());
        return double(*it);
    };
    const double lo = pct(0.005), hi = pct(0.995);
    return {lo, hi > lo ? hi : lo + 1.0};
}

const char* type_name(GDALDataType t) { return GDALGetDataTypeName(t); }

}  // namespace

void limit_gdal_block_cache(std::size_t mb) {
    detail::gdal_init();
    if (CPLGetConfigOption("GDAL_CACHEMAX", nullptr) != nullptr) return;  // the user's setting
    GDALSetCacheMax64(static_cast<GIntBig>(mb) * 1024 * 1024);
}

int choose_overview_level(const std::vector<double>& overview_factors, double source_px_per_output_px) {
    int best = 0;
    double best_factor = 1.0;
    for (std::size_t k = 0; k < overview_factors.size(); ++k) {
        const double f = overview_factors[k];
        // The tolerance keeps an overview whose factor equals the request (e.g. 4.0 vs 3.9999999).
        if (f > best_factor && f <= source_px_per_output_px * (1.0 + 1e-6)) {
            best = int(k) + 1;
            best_factor = f;
        }
    }
    return best;
}

struct GeoTiffSource::Impl {
    std::string path;
    GDALDatasetUniquePtr ds;
    std::vector<int> bands;  // 1-based, 3 (R, G, B) or 1 (grey)
    GDALDataType type = GDT_Byte;
    bool has_mask = false;
    std::pair<double, double> stretch{0.0, 255.0};
    std::vector<double> ov_factors;
    std::unique_ptr<detail::GeoReference> georef;
    Bounds bounds;
    mutable std::mutex mutex;

    GDALRasterBand* band(int b, int level) const {
        GDALRasterBand* rb = ds->GetRasterBand(b);
        return level == 0 ? rb : rb->GetOverview(level - 1);
    }
    detail::SourceCoords coords(const OutputGrid& grid) const {
        return detail::SourceCoords::build(grid.width_px, grid.height_px, [&](const Eigen::Vector2d& px) {
            return georef->pixel_of(grid.to_wgs84(px));
        });
    }
    // The window's colour samples as 8 bit (CV_8UC3 or CV_8UC1), box-averaged by GDAL to buffer_px when that is
    // smaller, and, when the file has one, its mask (0 where any averaged pixel had no data).
    void read_window(int level, const cv::Rect& win, const cv::Size& buffer_px, cv::Mat& pixels, cv::Mat& valid) const;
};

void GeoTiffSource::Impl::read_window(int level, const cv::Rect& win, const cv::Size& buffer_px, cv::Mat& pixels,
                                      cv::Mat& valid) const {
    const int nb = int(bands.size());
    const bool wide = type != GDT_Byte;
    cv::Mat raw(buffer_px, CV_MAKETYPE(wide ? CV_32F : CV_8U, nb));
    const int elem = wide ? 4 : 1;
    GDALRasterIOExtraArg average;
    INIT_RASTERIO_EXTRA_ARG(average);
    average.eResampleAlg = GRIORA_Average;
    for (int i = 0; i < nb; ++i) {
        if (band(bands[i], level)
                ->RasterIO(GF_Read, win.x, win.y, win.width, win.height, raw.data + i * elem, raw.cols, raw.rows,
                           wide ? GDT_Float32 : GDT_Byte, nb * elem, GSpacing(raw.step[0]), &average) != CE_None)
            throw Error(path + ": read failed (" + detail::QuietGdalErrors::last() + ")");
    }
    if (wide) {
        const double gain = 255.0 / (stretch.second - stretch.first);
        raw.convertTo(pixels, CV_MAKETYPE(CV_8U, nb), gain, -stretch.first * gain);
    } else {
        pixels = raw;
    }
    valid.release();
    if (has_mask) {
        valid.create(buffer_px, CV_8UC1);
        if (band(bands[0], level)
                ->GetMaskBand()
                ->RasterIO(GF_Read, win.x, win.y, win.width, win.height, valid.data, valid.cols, valid.rows, GDT_Byte,
                           1, GSpacing(valid.step[0]), &average) != CE_None)
            throw Error(path + ": mask read failed (" + detail::QuietGdalErrors::last() + ")");
        // A box with any pixel without data has no data.
        if (buffer_px != win.size()) cv::threshold(valid, valid, 254, 255, cv::THRESH_BINARY);
    }
}

GeoTiffSource::GeoTiffSource(const std::string& path, const GeoTiffOptions& options) : impl_(std::make_unique<Impl>()) {
    impl_->path = path;
    if (!std::filesystem::is_regular_file(path)) throw Error(path + ": file not found");
    detail::gdal_init();
    detail::QuietGdalErrors quiet;
    // The image drivers only (detail::kImageDrivers): a file named .tif that GDAL's CTable2 driver takes for a
    // PROJ grid made it allocate 1.7 GB while opening (found by tests/fuzz, fuzz_geotiff).
    impl_->ds.reset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, detail::kImageDrivers));
    if (!impl_->ds) throw Error(path + ": not a raster GDAL can read (" + detail::QuietGdalErrors::last() + ")");
    GDALDataset& ds = *impl_->ds;
    if (double(ds.GetRasterXSize()) * ds.GetRasterYSize() > kMaxRaster_px)
        throw Error(path + ": the header claims " + std::to_string(ds.GetRasterXSize()) + " x " +
                    std::to_string(ds.GetRasterYSize()) + " px, more than the 1e11 px a GeoTIFF may have (corrupt?)");
    if (ds.GetRasterCount() < 1) throw Error(path + ": no raster bands");
    // GDAL reads whole blocks: a header claiming one block of gigabytes (found by tests/fuzz, fuzz_geotiff: a
    // 1.6 GB malloc) is refused before the first read.
    {
        int block_w = 0, block_h = 0;
        ds.GetRasterBand(1)->GetBlockSize(&block_w, &block_h);
        const double block_bytes =
            double(block_w) * block_h * GDALGetDataTypeSizeBytes(ds.GetRasterBand(1)->GetRasterDataType());
        if (block_bytes > kMaxBlock_bytes)
            throw Error(path + ": blocks of " + std::to_string(block_w) + " x " + std::to_string(block_h) +
                        " px, more than 256 MB each (corrupt? re-tile it: gdal_translate -co TILED=YES)");
    }
    GeoTransform gt{};
    if (ds.GetGeoTransform(gt.data()) != CE_None) {
        if (ds.GetGCPCount() > 0) throw Error(path + ": georeferenced by GCPs only (warp it first with gdalwarp)");
        throw Error(path + ": no georeferencing (no geotransform)");
    }
    const OGRSpatialReference* srs = ds.GetSpatialRef();
    if (srs == nullptr || srs->IsEmpty()) throw Error(path + ": no CRS in the file");
    impl_->georef = std::make_unique<detail::GeoReference>(*srs, gt, path);
    impl_->bands = pick_bands(ds, path);
    impl_->type = ds.GetRasterBand(impl_->bands[0])->GetRasterDataType();
    for (int b : impl_->bands)
        if (ds.GetRasterBand(b)->GetRasterDataType() != impl_->type) throw Error(path + ": bands of mixed data types");
    if (GDALDataTypeIsComplex(impl_->type)) throw Error(path + ": complex samples (" + type_name(impl_->type) + ")");
    if (impl_->type != GDT_Byte)
        impl_->stretch = options.stretch_range ? *options.stretch_range : auto_stretch(ds, impl_->bands, path);
    if (!(impl_->stretch.second > impl_->stretch.first)) throw Error(path + ": empty stretch range");
    GDALRasterBand* first = ds.GetRasterBand(impl_->bands[0]);
    impl_->has_mask = first->GetMaskFlags() != GMF_ALL_VALID;
    for (int k = 0; k < first->GetOverviewCount(); ++k) {
        GDALRasterBand* ov = first->GetOverview(k);
        impl_->ov_factors.push_back(
            std::max(double(ds.GetRasterXSize()) / ov->GetXSize(), double(ds.GetRasterYSize()) / ov->GetYSize()));
    }
    impl_->bounds = impl_->georef->footprint(ds.GetRasterXSize(), ds.GetRasterYSize());
}

GeoTiffSource::~GeoTiffSource() = default;
GeoTiffSource::GeoTiffSource(GeoTiffSource&&) noexcept = default;
GeoTiffSource& GeoTiffSource::operator=(GeoTiffSource&&) noexcept = default;

std::string GeoTiffSource::describe() const {
    std::ostringstream os;
    os << "GeoTIFF " << impl_->path << ": " << width_px() << " x " << height_px() << " px, " << impl_->bands.size()
       << " x " << type_name(impl_->type) << (impl_->has_mask ? " + mask" : "") << ", " << impl_->georef->crs_label()
       << ", " << impl_->ov_factors.size() << " overviews";
    return os.str();
}

Bounds GeoTiffSource::bounds_wgs84() const { return impl_->bounds; }
int GeoTiffSource::width_px() const { return impl_->ds->GetRasterXSize(); }
int GeoTiffSource::height_px() const { return impl_->ds->GetRasterYSize(); }
GeoTransform GeoTiffSource::geotransform() const { return impl_->georef->geotransform(); }
std::vector<double> GeoTiffSource::overview_factors() const { return impl_->ov_factors; }
std::pair<double, double> GeoTiffSource::stretch_range() const { return impl_->stretch; }

cv::Mat GeoTiffSource::source_coords(const OutputGrid& grid) const {
    detail::check_grid(grid);
    std::lock_guard lock(impl_->mutex);
    const detail::SourceCoords sc = impl_->coords(grid);
    return detail::coords_matrix(sc, grid.width_px, grid.height_px);
}

ReadResult GeoTiffSource::read_impl(const OutputGrid& grid, Coverage coverage) {
    detail::check_grid(grid);
    std::lock_guard lock(impl_->mutex);
    detail::QuietGdalErrors quiet;
    const detail::SourceCoords sc = impl_->coords(grid);
    const double scale_px = sc.min_scale();
    const int level = choose_overview_level(impl_->ov_factors, scale_px);
    GDALRasterBand* first = impl_->band(impl_->bands[0], level);
    const cv::Size level_px(first->GetXSize(), first->GetYSize());
    // An overview's pixel grid spans the same extent as the full-resolution one.
    const Eigen::Vector2d scale(double(level_px.width) / width_px(), double(level_px.height) / height_px());
    const cv::Rect needed = detail::sample_window(sc, scale, level_px);
    if (needed.empty()) return ReadResult::missing(impl_->path + ": the request lies outside the raster", level);
    const int decim = detail::bounded_decimation(
        needed, detail::decimation(scale_px / (level == 0 ? 1.0 : impl_->ov_factors[level - 1])), level_px,
        {grid.width_px, grid.height_px});
    const cv::Rect win = detail::decimation_window(needed, decim, level_px);
    const cv::Size buffer_px = detail::decimated_size(win.size(), decim);
    // Buffer pixel = (level pixel - window origin) * buffer / window: exact for GDAL's averaging too.
    const Eigen::Vector2d k(double(buffer_px.width) / win.width, double(buffer_px.height) / win.height);
    cv::Mat pixels, valid, map_x, map_y;
    impl_->read_window(level, win, buffer_px, pixels, valid);
    sc.fill_remap(scale.cwiseProduct(k), Eigen::Vector2d(win.x * k.x(), win.y * k.y()), map_x, map_y);
    // Counted against the window, which is clipped to the raster: outside the window is outside the raster.
    return detail::finish(detail::sample_bilinear(pixels, valid, map_x, map_y), coverage, impl_->path, level);
}

}  // namespace host::imagery
