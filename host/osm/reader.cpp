// Reading roads with libosmium (the only file that includes it). libosmium's exceptions are translated into
// one-line host::osm::Error messages that name the file.
#include "host/osm/osm.h"
#include "host/osm/read_detail.h"

#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/visitor.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_set>

#include <unistd.h>

namespace host::osm {
namespace {

using detail::one_line;

using LocationIndex = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
using LocationHandler = osmium::handler::NodeLocationsForWays<LocationIndex, LocationIndex>;

// libosmium 2.19's PBF parser closes its file only when it has read to the end: every corrupt PBF left a descriptor
// open (found by tests/fuzz, fuzz_osm_pbf: "Too many open files" after ~12,000 inputs; a service reading many
// files would run out too). After a failed read, the descriptors of the file that the read opened are closed;
// the readers are gone by then (their threads joined), so nothing uses them.
class OpenedDescriptors {
public:
    explicit OpenedDescriptors(const std::string& path) : target_(absolute_path(path)), before_(on_target()) {}

    void close_leaked() const {
        for (const int fd : on_target())
            if (!before_.count(fd)) ::close(fd);
    }

private:
    static std::filesystem::path absolute_path(const std::string& path) {
        std::error_code ec;
        const auto p = std::filesystem::canonical(path, ec);
        return ec ? std::filesystem::path(path) : p;
    }
    // The descriptors open on the file (the listing's own descriptor points at /proc, never at the file).
    std::set<int> on_target() const {
        std::set<int> fds;
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd", ec)) {
            const std::string name = e.path().filename().string();
            if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
            std::error_code link_ec;
            if (std::filesystem::read_symlink(e.path(), link_ec) == target_ && !link_ec) fds.insert(std::stoi(name));
        }
        return fds;
    }

    std::filesystem::path target_;
    std::set<int> before_;  // open on the file before the read (the caller's own)
};

std::string describe(const Problem& p) {
    std::ostringstream os;
    os << "way " << p.way_id << ": " << p.key << "=" << p.value << ": " << p.what;
    return os.str();
}

class RoadHandler : public osmium::handler::Handler {
public:
    RoadHandler(const ReadOptions& options, RoadSet& out)
        : options_(options), out_(out), classes_(options.highway_classes.begin(), options.highway_classes.end()) {}

    void way(const osmium::Way& way) {
        const char* highway = way.tags()["highway"];
        if (highway == nullptr) return;
        if (classes_.count(highway) == 0) {
            ++out_.skipped[std::string("highway=") + highway];
            return;
        }
        // A highway drawn as a closed area (a square) has no centreline to tile along.
        if (const char* area = way.tags()["area"]; area != nullptr && std::string_view(area) == "yes") {
            ++out_.skipped["area"];
            return;
        }
        if (const char* tunnel = way.tags()["tunnel"];
            options_.skip_tunnels && tunnel != nullptr && std::string_view(tunnel) != "no") {
            ++out_.skipped["tunnel"];
            return;
        }

        Road road;
        road.way_id = way.id();
        std::vector<Tag> tags;
        for (const osmium::Tag& t : way.tags()) tags.push_back({t.key(), t.value()});
        std::vector<Problem> problems;
        parse_road_tags(tags, road, problems);

        // Runs of consecutive nodes that have a location and lie inside the area filter.
        std::vector<Road> parts;
        Road part = road;
        auto flush = [&] {
            if (part.node_ids.size() >= 2) parts.push_back(part);
            part.node_ids.clear();
            part.geometry.clear();
        };
        for (const osmium::NodeRef& nr : way.nodes()) {
            if (!nr.location().valid()) {
                problems.push_back({road.way_id, "node", std::to_string(nr.ref()), "node has no location in the file"});
                continue;  // a missing node is skipped, not a cut: the way continues across it
            }
            const geo::LatLon p{nr.location().lat(), nr.location().lon()};
            const bool outside =
                (options_.bbox && !options_.bbox->contains(p)) || (options_.polygon && !options_.polygon->contains(p));
            if (outside) {
                flush();
                continue;
            }
            if (!part.node_ids.empty() && part.node_ids.back() == nr.ref()) continue;
            part.node_ids.push_back(nr.ref());
            part.geometry.push_back(p);
        }
        flush();

        if (!problems.empty()) {
            if (!options_.lenient) throw Error(out_.file + ": " + describe(problems.front()));
            out_.problems.insert(out_.problems.end(), problems.begin(), problems.end());
        }
        if (parts.empty())
            ++out_.skipped[options_.bbox || options_.polygon ? "outside the area filter"
                                                             : "fewer than 2 located nodes"];
        for (Road& r : parts) out_.roads.push_back(std::move(r));
    }

private:
    const ReadOptions& options_;
    RoadSet& out_;
    std::unordered_set<std::string> classes_;
};

}  // namespace

RoadSet read_roads(const std::string& path, const ReadOptions& options) {
    RoadSet out;
    out.file = path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": cannot open: no such file");
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": cannot open: not a regular file");
    if (!std::ifstream(path).good()) throw Error(path + ": cannot open: not readable");
    const OpenedDescriptors descriptors(path);
    try {
        const osmium::io::File file(path);
        if (file.format() == osmium::io::file_format::unknown) {
            throw Error(path + ": unsupported file format (expected .osm, .osm.pbf, .osm.bz2 or .osm.gz)");
        }
        // Two passes, nodes then ways, so that any element order reads: Overpass writes the ways before their
        // nodes ("(way(...);>;);out;"), JOSM saves in edit order. A PBF pass over one entity type skips the
        // other's blocks undecoded, so the second pass costs little there. One handler for both passes: it sorts
        // its sparse index when the first way arrives.
        LocationIndex positive, negative;  // JOSM gives objects not yet uploaded negative ids
        LocationHandler locations(positive, negative);
        locations.ignore_errors();  // nodes absent from the file become invalid locations, reported per way
        {
            osmium::io::Reader nodes(file, osmium::osm_entity_bits::node);
            // A PBF whose header block is corrupt reads as an empty file; its error waits in the header.
            (void)nodes.header();
            osmium::apply(nodes, locations);
            nodes.close();
        }
        osmium::io::Reader ways(file, osmium::osm_entity_bits::way);
        (void)ways.header();
        RoadHandler roads(options, out);
        osmium::apply(ways, locations, roads);
        ways.close();
    } catch (const Error&) {
        descriptors.close_leaked();
        throw;
    } catch (const std::exception& e) {
        descriptors.close_leaked();
        throw Error(path + ": cannot read OSM data (truncated or corrupt file?): " + one_line(e.what()));
    }
    descriptors.close_leaked();
    detail::require_roads(out, path, "roads", options);
    return out;
}

}  // namespace host::osm
