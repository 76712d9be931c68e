#include "host/imagery/slippy.h"

#include "host/imagery/image_io.h"
#include "host/imagery/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <list>
#include <map>
#include <mutex>
#include <sstream>
#include <unordered_map>

namespace host::imagery {
namespace {

namespace fs = std::filesystem;
constexpr int kTile_px = 256;
constexpr int kMaxZoom = 22;  // world size 256 * 2^22 px still fits an int
const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".webp"};

bool is_number(const std::string& s) {
    return !s.empty() && s.size() < 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

struct TileRange {
    int x_min = 0, x_max = -1, y_min = 0, y_max = -1;
    std::size_t count = 0;
};

std::uint64_t key_of(int z, int x, int y) {
    return (std::uint64_t(z) << 56) | (std::uint64_t(x) << 28) | std::uint64_t(y);
}

}  // namespace

struct SlippyTileSource::Impl {
    std::string dir;
    SlippyOptions options;
    std::vector<int> zooms;
    std::map<int, TileRange> ranges;

    struct Entry {
        detail::Decoded tile;
        std::size_t bytes = 0;
        std::list<std::uint64_t>::iterator lru_pos;
    };
    std::list<std::uint64_t> lru;  // most recent first
    std::unordered_map<std::uint64_t, Entry> cache;
    std::unordered_map<std::uint64_t, std::string> bad;  // tiles known missing or undecodable, with the reason
    CacheStats stats;
    mutable std::mutex mutex;

    std::string tile_name(int z, int x, int y) const {
        return std::to_string(z) + "/" + std::to_string(x) + "/" + std::to_string(y);
    }

    // The decoded tile, or nullptr with *why set.
    const detail::Decoded* tile(int z, int x, int y, std::string* why) {
        const std::uint64_t key = key_of(z, x, y);
        if (auto it = cache.find(key); it != cache.end()) {
            ++stats.hits;
            lru.splice(lru.begin(), lru, it->second.lru_pos);
            return &it->second.tile;
        }
        if (auto it = bad.find(key); it != bad.end()) {
            *why = it->second;
            return nullptr;
        }
        const fs::path base = fs::path(dir) / std::to_string(z) / std::to_string(x) / std::to_string(y);
        std::string path;
        for (const char* ext : kExtensions) {
            fs::path p = base;
            p += ext;
            if (fs::is_regular_file(p)) {
                path = p.string();
                break;
            }
        }
        Entry e;
        if (path.empty()) {
            *why = "missing tile " + tile_name(z, x, y) + " in " + dir;
        } else if (!detail::decode_image(path, e.tile)) {
            *why = path + ": cannot decode tile";
        } else if (e.tile.rgb.cols != kTile_px || e.tile.rgb.rows != kTile_px) {
            *why = path + ": tile is " + std::to_string(e.tile.rgb.cols) + " x " + std::to_string(e.tile.rgb.rows) +
                   " px, not 256 x 256";
        }
        if (!why->empty()) {
            bad.emplace(key, *why);
            return nullptr;
        }
        ++stats.misses;
        e.bytes = e.tile.rgb.total() * e.tile.rgb.elemSize() + e.tile.valid.total();
        lru.push_front(key);
        e.lru_pos = lru.begin();
        stats.bytes += e.bytes;
        ++stats.tiles;
        const detail::Decoded* out = &cache.emplace(key, std::move(e)).first->second.tile;
        // Never evict the tile just decoded: the caller copies it before asking for the next one.
        while (stats.bytes > options.cache_bytes && lru.size() > 1) {
            const auto victim = cache.find(lru.back());
            stats.bytes -= victim->second.bytes;
            --stats.tiles;
            cache.erase(victim);
            lru.pop_back();
        }
        return out;
    }

    int pick_zoom(double lat_deg, double gsd_m_per_px, std::string* why) const {
        const int needed = geo::web_mercator::zoom_for_gsd(lat_deg, gsd_m_per_px);
        for (int z : zooms)
            if (z >= needed) return z;
        if (options.allow_coarser_zoom) return zooms.back();
        std::ostringstream os;
        os << dir << ": the finest zoom is " << zooms.back() << ", " << gsd_m_per_px << " m/px needs zoom " << needed;
        *why = os.str();
        return -1;
    }
};

SlippyTileSource::SlippyTileSource(const std::string& dir, const SlippyOptions& options)
    : impl_(std::make_unique<Impl>()) {
    impl_->dir = dir;
    impl_->options = options;
    if (!fs::is_directory(dir)) throw Error(dir + ": tile folder not found");
    for (const fs::directory_entry& zdir : fs::directory_iterator(dir)) {
        const std::string zname = zdir.path().filename().string();
        if (!zdir.is_directory() || !is_number(zname) || std::stoi(zname) > kMaxZoom) continue;
        TileRange range;
        for (const fs::directory_entry& xdir : fs::directory_iterator(zdir.path())) {
            const std::string xname = xdir.path().filename().string();
            if (!xdir.is_directory() || !is_number(xname)) continue;
            for (const fs::directory_entry& f : fs::directory_iterator(xdir.path())) {
                const std::string stem = f.path().stem().string(), ext = f.path().extension().string();
                if (!is_number(stem) ||
                    std::find(std::begin(kExtensions), std::end(kExtensions), ext) == std::end(kExtensions))
                    continue;
                const int x = std::stoi(xname), y = std::stoi(stem);
                if (range.count++ == 0) range = {x, x, y, y, 1};
                range.x_min = std::min(range.x_min, x);
                range.x_max = std::max(range.x_max, x);
                range.y_min = std::min(range.y_min, y);
                range.y_max = std::max(range.y_max, y);
            }
        }
        if (range.count > 0) impl_->ranges[std::stoi(zname)] = range;
    }
    if (impl_->ranges.empty()) throw Error(dir + ": no z/x/y.{png,jpg,jpeg,webp} tiles");
    for (const auto& [z, r] : impl_->ranges) impl_->zooms.push_back(z);
}

SlippyTileSource::~SlippyTileSource() = default;
SlippyTileSource::SlippyTileSource(SlippyTileSource&&) noexcept = default;
SlippyTileSource& SlippyTileSource::operator=(SlippyTileSource&&) noexcept = default;

std::string SlippyTileSource::describe() const {
    std::ostringstream os;
    const int z = impl_->zooms.back();
    os << "slippy tiles " << impl_->dir << ": zooms " << impl_->zooms.front() << ".." << z << ", "
       << impl_->ranges.at(z).count << " tiles at zoom " << z << ", cache " << (impl_->options.cache_bytes >> 20)
       << " MiB";
    return os.str();
}

Bounds SlippyTileSource::bounds_wgs84() const {
    const int z = impl_->zooms.back();
    const TileRange& r = impl_->ranges.at(z);
    const geo::LatLon nw = geo::web_mercator::from_pixel({double(r.x_min) * kTile_px, double(r.y_min) * kTile_px}, z);
    const geo::LatLon se =
        geo::web_mercator::from_pixel({double(r.x_max + 1) * kTile_px, double(r.y_max + 1) * kTile_px}, z);
    return {se.lat_deg, nw.lon_deg, nw.lat_deg, se.lon_deg};
}

const std::vector<int>& SlippyTileSource::zooms() const { return impl_->zooms; }

SlippyTileSource::CacheStats SlippyTileSource::cache_stats() const {
    std::lock_guard lock(impl_->mutex);
    return impl_->stats;
}

ReadResult SlippyTileSource::read_impl(const OutputGrid& grid, Coverage coverage) {
    detail::check_grid(grid);
    std::lock_guard lock(impl_->mutex);
    const geo::LatLon centre = grid.to_wgs84({0.5 * grid.width_px, 0.5 * grid.height_px});
    std::string why;
    const int z = impl_->pick_zoom(centre.lat_deg, grid.gsd_m_per_px, &why);
    if (z < 0) return ReadResult::missing(why);
    const detail::SourceCoords sc = detail::SourceCoords::build(
        grid.width_px, grid.height_px,
        [&](const Eigen::Vector2d& px) { return geo::web_mercator::to_pixel(grid.to_wgs84(px), z); });
    const int world_px = kTile_px << z;
    const cv::Rect win = detail::sample_window(sc, {1.0, 1.0}, {world_px, world_px});
    if (win.empty()) return ReadResult::missing(impl_->dir + ": the request lies outside the Web Mercator world", z);
    const int tx0 = win.x / kTile_px, tx1 = (win.x + win.width - 1) / kTile_px;
    const int ty0 = win.y / kTile_px, ty1 = (win.y + win.height - 1) / kTile_px;
    const int ntx = tx1 - tx0 + 1, nty = ty1 - ty0 + 1;
    if (ntx * nty > impl_->options.max_tiles_per_read) {
        std::ostringstream os;
        os << impl_->dir << ": the request needs " << ntx * nty << " tiles at zoom " << z << " (more than "
           << impl_->options.max_tiles_per_read << ")";
        return ReadResult::missing(os.str(), z);
    }
    // cv::remap asserts on sides of SHRT_MAX: a long thin request (32768 x 1 px) fits the tile count above.
    if (std::max(ntx, nty) * kTile_px > detail::kMaxBufferSide_px) {
        std::ostringstream os;
        os << impl_->dir << ": the request needs a mosaic of " << ntx << " x " << nty << " tiles at zoom " << z
           << " (more than " << detail::kMaxBufferSide_px << " px on a side; read it in smaller pieces)";
        return ReadResult::missing(os.str(), z);
    }
    cv::Mat mosaic(nty * kTile_px, ntx * kTile_px, CV_8UC3), valid;
    std::vector<std::string> missing;
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
            std::string tile_why;
            const detail::Decoded* t = impl_->tile(z, tx, ty, &tile_why);
            const cv::Rect dst((tx - tx0) * kTile_px, (ty - ty0) * kTile_px, kTile_px, kTile_px);
            if (t == nullptr) {
                missing.push_back(tile_why);
                if (valid.empty()) valid = cv::Mat(mosaic.size(), CV_8UC1, cv::Scalar(255));
                valid(dst).setTo(0);
                mosaic(dst).setTo(cv::Scalar::all(0));
                continue;
            }
            t->rgb.copyTo(mosaic(dst));
            if (!t->valid.empty() && valid.empty()) valid = cv::Mat(mosaic.size(), CV_8UC1, cv::Scalar(255));
            if (!t->valid.empty()) t->valid.copyTo(valid(dst));
        }
    std::string tiles_missing;
    if (!missing.empty()) {
        tiles_missing = missing.front();
        if (missing.size() > 1) tiles_missing += " (and " + std::to_string(missing.size() - 1) + " more tiles)";
        // Reading on would only say how many pixels the tiles hold.
        if (coverage == Coverage::kComplete) return ReadResult::missing(std::move(tiles_missing), z);
    }
    cv::Mat map_x, map_y;
    sc.fill_remap({1.0, 1.0}, Eigen::Vector2d(double(tx0) * kTile_px, double(ty0) * kTile_px), map_x, map_y);
    return detail::finish(detail::sample_bilinear(mosaic, valid, map_x, map_y), coverage,
                          impl_->dir + " at zoom " + std::to_string(z), z, tiles_missing);
}

}  // namespace host::imagery
