#include "host/hdmap/detail.h"

#include <unistd.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace host::hdmap {

std::string read_text_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open the file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw Error(path + ": read error");
    return ss.str();
}

namespace detail {

void write_text_file(const std::string& path, const std::string& text) {
    // Into `file`; false when the write failed. Open errors name `path`, which is what the caller asked for.
    const auto write_to = [&](const std::string& file) {
        std::ofstream out(file, std::ios::binary);
        if (!out) throw Error(path + ": cannot open for writing");
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        out.close();
        return static_cast<bool>(out);
    };
    // A temporary file beside it, renamed over it when complete: a reader (or a run that stops midway) sees the
    // old file or the new one, never a part of it. The process id keeps two writers' temporaries apart. What is
    // there and not a regular file (/dev/stdout, a pipe) is written in place: a rename would replace it.
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
        if (!write_to(path)) throw Error(path + ": write failed");
        return;
    }
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    if (!write_to(tmp)) {
        std::filesystem::remove(tmp, ec);
        throw Error(path + ": write failed (disk full?)");
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(path + ": cannot replace the file: " + ec.message());
    }
}

void Problems::report(const std::string& what) {
    if (!lenient_) fail(what);
    list_.push_back(file_ + ": " + what);
}

void Problems::fail(const std::string& what) const { throw Error(file_ + ": " + what); }

bool parse_double(std::string_view text, double& value) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '+')) text.remove_prefix(1);
    while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
    if (text.empty()) return false;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), value);
    return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

namespace {

// A reader's NaN or out-of-range point is its file's problem, not a geo::Error without the file's name (found by
// tests/fuzz, fuzz_opendrive: "invalid WGS84 coordinate (lat -nan, lon -nan)" escaped read_opendrive).
Eigen::Vector2d to_local(const geo::LocalFrame& frame, const geo::LatLon& p, const std::string& what,
                         Problems& problems) {
    try {
        return frame.to_local(p);
    } catch (const geo::Error& e) { problems.fail(what + ": " + e.what()); }
}

}  // namespace

Map finish(WgsMap&& wgs, const ReadOptions& opt, Problems& problems, bool allow_empty) {
    std::vector<geo::LatLon> all;
    for (const auto& pts : wgs.points) all.insert(all.end(), pts.begin(), pts.end());
    if (all.empty() && !allow_empty) problems.fail("no lane boundaries found");
    // A map centred beyond +-84 deg (a corrupt coordinate) has no local frame: geo::Error, which callers do not
    // expect from a reader (found by tests/fuzz, fuzz_lanelet2).
    const geo::LocalFrame frame = [&] {
        try {
            return geo::LocalFrame(opt.origin ? *opt.origin : bbox_centre(all));
        } catch (const geo::Error& e) { problems.fail(std::string("no local frame for the map (") + e.what() + ")"); }
    }();

    Map map;
    map.crs = frame.crs();
    map.source_crs = std::move(wgs.source_crs);
    std::vector<int> new_index(wgs.boundaries.size(), -1);
    for (std::size_t i = 0; i < wgs.boundaries.size(); ++i) {
        Boundary& b = wgs.boundaries[i];
        if (wgs.points[i].size() < 2) {
            problems.report("boundary " + b.source_id + " has fewer than 2 points (dropped)");
            continue;
        }
        b.points_local.clear();
        b.points_local.reserve(wgs.points[i].size());
        for (const geo::LatLon& p : wgs.points[i])
            b.points_local.push_back(to_local(frame, p, "boundary " + b.source_id, problems));
        new_index[i] = static_cast<int>(map.boundaries.size());
        map.boundaries.push_back(std::move(b));
    }
    for (Lane& lane : wgs.lanes) {
        for (std::vector<int>* side : {&lane.left, &lane.right}) {
            std::vector<int> kept;
            for (int id : *side) {
                if (id >= 0 && new_index[static_cast<std::size_t>(id)] >= 0)
                    kept.push_back(new_index[static_cast<std::size_t>(id)]);
            }
            *side = std::move(kept);
        }
    }
    for (std::size_t i = 0; i < wgs.centerlines.size() && i < wgs.lanes.size(); ++i) {
        for (const geo::LatLon& p : wgs.centerlines[i])
            wgs.lanes[i].centerline_local.push_back(to_local(frame, p, "lane " + wgs.lanes[i].source_id, problems));
    }
    map.lanes = std::move(wgs.lanes);
    map.problems = problems.take();
    return map;
}

}  // namespace detail
}  // namespace host::hdmap
