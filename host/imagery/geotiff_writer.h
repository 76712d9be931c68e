#pragma once
// Writing a georeferenced RGB GeoTIFF (the synthetic world's imagery mosaics; host/world). GDAL stays inside
// host/imagery. The file reads back with GeoTiffSource.
#include "host/imagery/imagery.h"

#include <string>

namespace host::imagery {

struct GeoTiffWriteOptions {
    // "DEFLATE" (lossless, default), "JPEG" (YCbCr, lossy, ~10x smaller), "NONE".
    std::string compression = "DEFLATE";
    int jpeg_quality = 90;
    bool overviews = true;  // internal overviews 2, 4, 8, ... down to ~256 px (GeoTiffSource picks them)
};

// rgb: CV_8UC3 in R, G, B order. gt: pixel -> crs (GDAL order). crs: "EPSG:<n>", a PROJ string or WKT.
// Throws Error naming the file when the CRS is unknown or the file cannot be written.
void write_geotiff(const std::string& path, const cv::Mat& rgb, const GeoTransform& gt, const std::string& crs,
                   const GeoTiffWriteOptions& options = {});

}  // namespace host::imagery
