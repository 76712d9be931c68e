#include "host/world/mosaic.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "host/imagery/geotiff_writer.h"

namespace host::world {

RenderedMosaic render_mosaic(const AerialRenderer& renderer, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                             const MosaicConfig& cfg) {
    if (!(hi.x() > lo.x() && hi.y() > lo.y() && cfg.gsd_m_per_px > 0 && cfg.block_px >= 16))
        throw Error("render_mosaic: empty rectangle or bad gsd/block size");
    RenderedMosaic m;
    m.gsd_m_per_px = cfg.gsd_m_per_px;
    const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / cfg.gsd_m_per_px));
    const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / cfg.gsd_m_per_px));
    if (static_cast<double>(w) * h > 1.2e9) throw Error("render_mosaic: mosaic above 1.2 gigapixels");
    m.top_left_local = {lo.x(), lo.y() + h * cfg.gsd_m_per_px};
    m.rgb.create(h, w, CV_8UC3);
    const int B = cfg.block_px, bx = (w + B - 1) / B, by = (h + B - 1) / B;
    std::atomic<int> next{0};
    auto work = [&] {
        cv::Mat block;
        for (int k; (k = next++) < bx * by;) {
            const int x0 = (k % bx) * B, y0 = (k / bx) * B;
            geo::TileGeometry t;
            t.width_px = t.height_px = B;
            t.gsd_m_per_px = cfg.gsd_m_per_px;
            t.centre_local = {m.top_left_local.x() + (x0 + 0.5 * B) * cfg.gsd_m_per_px,
                              m.top_left_local.y() - (y0 + 0.5 * B) * cfg.gsd_m_per_px};
            renderer.render(t, cfg.variation, block);
            const cv::Rect dst(x0, y0, std::min(B, w - x0), std::min(B, h - y0));
            block(cv::Rect(0, 0, dst.width, dst.height)).copyTo(m.rgb(dst));
        }
    };
    const int n =
        cfg.num_threads > 0 ? cfg.num_threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (int i = 1; i < n; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    return m;
}

void write_mosaic_geotiff(const RenderedMosaic& m, const geo::Crs& crs, const std::string& path, int jpeg_quality) {
    const imagery::GeoTransform gt{m.top_left_local.x(), m.gsd_m_per_px, 0.0, m.top_left_local.y(), 0.0,
                                   -m.gsd_m_per_px};
    imagery::GeoTiffWriteOptions opt;
    opt.compression = jpeg_quality > 0 ? "JPEG" : "DEFLATE";
    opt.jpeg_quality = jpeg_quality;
    try {
        imagery::write_geotiff(path, m.rgb, gt, crs.proj_string(), opt);
    } catch (const imagery::Error& e) { throw Error(e.what()); }
}

}  // namespace host::world
