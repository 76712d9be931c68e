#include "host/imagery/geotiff_writer.h"

#include "host/imagery/georef.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <memory>
#include <vector>

namespace host::imagery {

void write_geotiff(const std::string& path, const cv::Mat& rgb, const GeoTransform& gt, const std::string& crs,
                   const GeoTiffWriteOptions& options) {
    if (rgb.type() != CV_8UC3 || rgb.empty()) throw Error(path + ": write_geotiff needs a non-empty CV_8UC3 image");
    detail::gdal_init();
    detail::QuietGdalErrors quiet;
    OGRSpatialReference srs;
    if (srs.SetFromUserInput(crs.c_str()) != OGRERR_NONE) throw Error(path + ": unknown CRS '" + crs + "'");
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    const std::string wkt_text = wkt ? wkt : "";
    CPLFree(wkt);
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!driver) throw Error(path + ": GDAL has no GTiff driver");
    std::vector<std::string> opts{"TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256", "COMPRESS=" + options.compression};
    if (options.compression == "JPEG") {
        opts.push_back("PHOTOMETRIC=YCBCR");
        opts.push_back("JPEG_QUALITY=" + std::to_string(options.jpeg_quality));
    } else if (options.compression == "DEFLATE") {
        opts.push_back("PREDICTOR=2");
    }
    std::vector<char*> copt;
    for (auto& o : opts) copt.push_back(o.data());
    copt.push_back(nullptr);
    struct Close {
        void operator()(GDALDataset* d) const { GDALClose(d); }
    };
    std::unique_ptr<GDALDataset, Close> ds(driver->Create(path.c_str(), rgb.cols, rgb.rows, 3, GDT_Byte, copt.data()));
    if (!ds) throw Error(path + ": cannot create (" + detail::QuietGdalErrors::last() + ")");
    GeoTransform g = gt;
    ds->SetGeoTransform(g.data());
    ds->SetProjection(wkt_text.c_str());
    // Pixel-interleaved RGB straight from the cv::Mat rows.
    int bands[3] = {1, 2, 3};
    if (ds->RasterIO(GF_Write, 0, 0, rgb.cols, rgb.rows, const_cast<uchar*>(rgb.ptr()), rgb.cols, rgb.rows, GDT_Byte, 3,
                     bands, 3, static_cast<GSpacing>(rgb.step[0]), 1, nullptr) != CE_None)
        throw Error(path + ": write failed (" + detail::QuietGdalErrors::last() + ")");
    for (int b = 1; b <= 3; ++b)
        ds->GetRasterBand(b)->SetColorInterpretation(b == 1 ? GCI_RedBand : b == 2 ? GCI_GreenBand : GCI_BlueBand);
    if (options.overviews) {
        std::vector<int> levels;
        for (int f = 2; std::max(rgb.cols, rgb.rows) / f >= 256; f *= 2) levels.push_back(f);
        if (!levels.empty() && ds->BuildOverviews("AVERAGE", static_cast<int>(levels.size()), levels.data(), 0, nullptr,
                                                  nullptr, nullptr) != CE_None)
            throw Error(path + ": building overviews failed (" + detail::QuietGdalErrors::last() + ")");
    }
    CPLErrorReset();
    ds.reset();
    if (CPLGetLastErrorType() == CE_Failure) throw Error(path + ": GDAL reported a failure while closing");
}

}  // namespace host::imagery
