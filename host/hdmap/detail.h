#pragma once
// Shared by the readers (not part of the public API): problem collection and the WGS84 -> local-frame step
// that every reader ends with.
#include <string>
#include <string_view>
#include <vector>

#include "host/geo/geo.h"
#include "host/hdmap/io.h"
#include "host/hdmap/map.h"

namespace host::hdmap::detail {

// Strict mode throws the first problem; lenient mode collects them. Messages are "<file>: <what>".
class Problems {
public:
    Problems(std::string file, bool lenient) : file_(std::move(file)), lenient_(lenient) {}
    void report(const std::string& what);
    // Always throws: for problems no mode can recover from (unreadable file, syntax error).
    [[noreturn]] void fail(const std::string& what) const;
    const std::string& file() const { return file_; }
    std::vector<std::string> take() { return std::move(list_); }

private:
    std::string file_;
    bool lenient_;
    std::vector<std::string> list_;
};

// A map whose boundary points are still WGS84 (the readers' common intermediate form).
struct WgsMap {
    std::string source_crs;
    std::vector<Boundary> boundaries;              // points_local empty until finish()
    std::vector<std::vector<geo::LatLon>> points;  // one list per boundary
    std::vector<Lane> lanes;
    std::vector<std::vector<geo::LatLon>> centerlines;  // one per lane or empty (then no lane has one)
};

// Picks the frame origin (opt.origin or the bbox centre), converts every point, drops boundaries with fewer
// than 2 points (reported) and returns the model. An empty map is an error unless allow_empty.
Map finish(WgsMap&& wgs, const ReadOptions& opt, Problems& problems, bool allow_empty = false);

// Writes a whole file atomically (a temporary beside it, renamed over it); an Error naming it on failure.
void write_text_file(const std::string& path, const std::string& text);

// Parses a double from the whole of text; false if text is not a number.
bool parse_double(std::string_view text, double& value);

}  // namespace host::hdmap::detail
