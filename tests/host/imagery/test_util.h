#pragma once
// Shared by the imagery tests: data paths, temporary folders, and an independent GDAL/OGR reference for
// "where does this WGS84 point fall in this raster" and "what is the bilinear value there".
#include "common/temp_dir.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "host/geo/geo.h"

namespace imagery_test {

inline std::string data(const std::string& rel) { return std::string(SIO_SHARED_DIR) + "/data/" + rel; }
inline bool have(const std::string& rel) { return std::filesystem::exists(data(rel)); }

using sio_test::TempDir;

// The reference mapping, written directly against GDAL/OGR: WGS84 -> the file's CRS -> inverse geotransform,
// one point at a time (no control grid).
class GdalReference {
public:
    explicit GdalReference(const std::string& path) {
        GDALAllRegister();
        ds_.reset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
        if (!ds_) throw std::runtime_error("reference: cannot open " + path);
        ds_->GetGeoTransform(gt_.data());
        if (!GDALInvGeoTransform(gt_.data(), inv_.data())) throw std::runtime_error("reference: degenerate " + path);
        OGRSpatialReference file_crs(*ds_->GetSpatialRef());
        file_crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
        OGRSpatialReference wgs84;
        wgs84.importFromEPSG(4326);
        wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
        ct_.reset(OGRCreateCoordinateTransformation(&wgs84, &file_crs));
    }
    Eigen::Vector2d pixel_of(const host::geo::LatLon& p) const {
        double x = p.lon_deg, y = p.lat_deg;
        EXPECT_TRUE(ct_->Transform(1, &x, &y));
        Eigen::Vector2d px;
        GDALApplyGeoTransform(const_cast<double*>(inv_.data()), x, y, &px.x(), &px.y());
        return px;
    }
    // The whole raster (bands 1..3, or band 1 repeated), 8 bit, R, G, B; level > 0 reads the level-th overview.
    cv::Mat read_all(int level = 0) const {
        GDALRasterBand* b1 = band(1, level);
        cv::Mat out(b1->GetYSize(), b1->GetXSize(), CV_8UC3);
        for (int i = 0; i < 3; ++i) {
            const int b = ds_->GetRasterCount() >= 3 ? i + 1 : 1;
            EXPECT_EQ(band(b, level)->RasterIO(GF_Read, 0, 0, out.cols, out.rows, out.data + i, out.cols, out.rows,
                                               GDT_Byte, 3, GSpacing(out.step[0]), nullptr),
                      CE_None);
        }
        return out;
    }
    GDALDataset& dataset() const { return *ds_; }

private:
    GDALRasterBand* band(int b, int level) const {
        GDALRasterBand* rb = ds_->GetRasterBand(b);
        return level == 0 ? rb : rb->GetOverview(level - 1);
    }
    GDALDatasetUniquePtr ds_;
    std::array<double, 6> gt_{}, inv_{};
    struct CtDeleter {
        void operator()(OGRCoordinateTransformation* ct) const { OGRCoordinateTransformation::DestroyCT(ct); }
    };
    std::unique_ptr<OGRCoordinateTransformation, CtDeleter> ct_;
};

// Plain-loop bilinear sample of img (CV_8UC3) at continuous source coordinates s (corner origin), edges
// replicated: the value a perfect resampler would produce.
inline cv::Vec3d bilinear(const cv::Mat& img, const Eigen::Vector2d& s) {
    const double x = s.x() - 0.5, y = s.y() - 0.5;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const double tx = x - x0, ty = y - y0;
    const auto at = [&](int c, int r) {
        const cv::Vec3b v = img.at<cv::Vec3b>(std::clamp(r, 0, img.rows - 1), std::clamp(c, 0, img.cols - 1));
        return cv::Vec3d(v[0], v[1], v[2]);
    };
    return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) +
           ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
}

// Compares an image with a plain-loop bilinear sample of ref at coords (CV_64FC2, corner origin).
struct Diff {
    double mean_abs = 0.0;
    double max_abs = 0.0;
};
inline Diff compare_with_bilinear(const cv::Mat& image, const cv::Mat& ref, const cv::Mat& coords) {
    Diff d;
    for (int r = 0; r < image.rows; ++r)
        for (int c = 0; c < image.cols; ++c) {
            const cv::Vec2d s = coords.at<cv::Vec2d>(r, c);
            const cv::Vec3d want = bilinear(ref, {s[0], s[1]});
            const cv::Vec3b got = image.at<cv::Vec3b>(r, c);
            for (int k = 0; k < 3; ++k) {
                const double e = std::abs(got[k] - want[k]);
                d.mean_abs += e;
                d.max_abs = std::max(d.max_abs, e);
            }
        }
    d.mean_abs /= 3.0 * double(image.total());
    return d;
}

inline double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar m = cv::mean(d);
    return (m[0] + m[1] + m[2]) / 3.0;
}

}  // namespace imagery_test
