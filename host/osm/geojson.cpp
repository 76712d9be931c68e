// Road centre lines from GeoJSON. Properties go through parse_road_tags (tags.cpp), so a GeoJSON road and an
// OSM way with the same tags become the same Road.
#include "host/osm/geojson.h"
#include "host/osm/read_detail.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_set>
#include <utility>

namespace host::osm {
namespace {

using detail::one_line;

using nlohmann::json;

// A property as an OSM tag value; nullopt when absent. Shapefile-to-GeoJSON conversions (SpaceNet's OSM files)
// write missing attributes as the string "None", so that counts as absent too.
std::optional<std::string> tag_value(const json& v) {
    if (v.is_null()) return std::nullopt;
    if (v.is_string()) {
        const auto& s = v.get_ref<const std::string&>();
        if (s.empty() || s == "None") return std::nullopt;
        return s;
    }
    if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
    if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
    if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());
    if (v.is_number_float()) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, v.get<double>());  // shortest form: 7.5 -> "7.5"
        return std::string(buf, r.ptr);
    }
    return v.dump();  // an object or array: kept as text, so parse_road_tags reports it as malformed
}

// "way/123", "123" or 123 -> 123 (OSM ids as GeoJSON exporters write them).
std::optional<std::int64_t> parse_id(const json& v) {
    if (v.is_number_integer()) return v.get<std::int64_t>();
    if (v.is_number_unsigned()) return static_cast<std::int64_t>(v.get<std::uint64_t>());
    if (!v.is_string()) return std::nullopt;
    std::string_view s = v.get_ref<const std::string&>();
    if (const auto slash = s.rfind('/'); slash != std::string_view::npos) s.remove_prefix(slash + 1);
    std::int64_t id = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
    if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
    return id;
}

// SpaceNet 3's road_type codes, in the OSM classes they were defined from.
std::optional<std::string> spacenet_class(const std::string& code) {
    static const std::map<std::string, std::string> kClasses = {
        {"1", "motorway"},    {"2", "primary"},      {"3", "secondary"}, {"4", "tertiary"},
        {"5", "residential"}, {"6", "unclassified"}, {"7", "track"}};
    const auto it = kClasses.find(code);
    if (it == kClasses.end()) return std::nullopt;
    return it->second;
}

// The legacy (2008) GeoJSON "crs" member: absent means WGS84 (RFC 7946); a named one must be WGS84 lon/lat.
void check_crs(const json& doc, const std::string& path) {
    const auto it = doc.find("crs");
    if (it == doc.end() || it->is_null()) return;
    std::string name;
    if (it->is_object() && it->contains("properties") && (*it)["properties"].is_object()) {
        const json& p = (*it)["properties"];
        if (p.contains("name") && p["name"].is_string()) name = p["name"].get<std::string>();
    }
    // EPSG:4326 formally has lat/lon axis order, but every GeoJSON writer that names it writes lon/lat.
    static const std::unordered_set<std::string> kWgs84 = {
        "urn:ogc:def:crs:OGC:1.3:CRS84", "urn:ogc:def:crs:OGC::CRS84", "CRS84",    "OGC:CRS84",
        "urn:ogc:def:crs:EPSG::4326",    "urn:ogc:def:crs:EPSG:4326",  "EPSG:4326"};
    if (kWgs84.count(name) == 0) {
        throw Error(path + ": crs " + (name.empty() ? it->dump() : name) +
                    " is not WGS84 lon/lat (reproject to EPSG:4326, e.g. ogr2ogr -t_srs EPSG:4326)");
    }
}

// One LineString's positions, or a one-line reason why they are not [lon, lat(, alt)] numbers in range.
std::optional<std::vector<geo::LatLon>> parse_line(const json& coords, std::string& why) {
    if (!coords.is_array()) {
        why = "coordinates is not an array of positions";
        return std::nullopt;
    }
    std::vector<geo::LatLon> line;
    line.reserve(coords.size());
    for (const json& pos : coords) {
        if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number()) {
            why = "position " + one_line(pos.dump()) + " is not [lon, lat] numbers";
            return std::nullopt;
        }
        const double lon = pos[0].get<double>(), lat = pos[1].get<double>();
        if (!std::isfinite(lon) || !std::isfinite(lat) || std::abs(lat) > 90.0 || std::abs(lon) > 180.0) {
            why = "position " + one_line(pos.dump()) + " is outside WGS84 lon/lat (projected coordinates?)";
            return std::nullopt;
        }
        line.push_back({lat, lon});
    }
    return line;
}

struct Reader {
    const std::string& path;
    const ReadOptions& options;
    RoadSet& out;
    std::unordered_set<std::string> classes{options.highway_classes.begin(), options.highway_classes.end()};
    std::map<std::pair<double, double>, std::int64_t> node_of;  // exact (lon, lat) -> made-up node id

    // Strict: throws naming the file and feature; lenient: records the problems.
    void report(std::size_t feature, std::vector<Problem> problems) {
        if (problems.empty()) return;
        if (!options.lenient) {
            const Problem& p = problems.front();
            std::ostringstream os;
            os << path << ": feature " << feature << " (id " << p.way_id << "): " << p.key;
            if (!p.value.empty()) os << "=" << p.value;
            os << ": " << p.what;
            throw Error(os.str());
        }
        out.problems.insert(out.problems.end(), problems.begin(), problems.end());
    }

    // The properties as OSM tags: OSM keys as they are, SpaceNet's attributes under the OSM key they stand for
    // (only when that key is absent). `renamed` maps an OSM key back to the property it came from, so a problem
    // names the property the user sees in the file.
    std::vector<Tag> tags_of(const json& props, std::int64_t way_id, std::map<std::string, std::string>& renamed,
                             std::vector<Problem>& problems) const {
        std::vector<Tag> tags;
        if (!props.is_object()) return tags;
        static const char* const kKeys[] = {"highway", "name",  "lanes",    "lanes:forward", "lanes:backward",
                                            "oneway",  "width", "junction", "area"};
        std::unordered_set<std::string> have;
        for (const char* k : kKeys) {
            if (const auto it = props.find(k); it != props.end()) {
                if (auto v = tag_value(*it)) {
                    tags.push_back({k, *v});
                    have.insert(k);
                }
            }
        }
        auto value = [&](const char* key) -> std::optional<std::string> {
            const auto it = props.find(key);
            return it == props.end() ? std::nullopt : tag_value(*it);
        };
        if (const auto rt = value("road_type"); rt && !have.count("highway")) {
            if (auto cls = spacenet_class(*rt))
                tags.push_back({"highway", *cls});
            else
                problems.push_back({way_id, "road_type", *rt, "not a SpaceNet road_type (1..7)"});
        }
        if (const auto ln = value("lane_number"); ln && !have.count("lanes")) {
            // SpaceNet's lane_number is the total over both directions, as OSM's lanes.
            tags.push_back({"lanes", *ln});
            renamed["lanes"] = "lane_number";
        }
        if (const auto ow = value("one_way_ty"); ow && !have.count("oneway")) {
            if (*ow == "1")
                tags.push_back({"oneway", "yes"});
            else if (*ow == "2")
                tags.push_back({"oneway", "no"});
            else if (*ow != "3")  // 3 = unknown: absent
                problems.push_back(
                    {way_id, "one_way_ty", *ow, "not a SpaceNet one_way_ty (1 one-way, 2 two-way, 3 unknown)"});
        }
        return tags;
    }

    std::int64_t way_id_of(const json& feature, const json& props, std::size_t index) const {
        if (props.is_object()) {
            for (const char* k : {"id", "@id", "osm_id"})
                if (const auto it = props.find(k); it != props.end())
                    if (auto id = parse_id(*it)) return *id;
        }
        if (const auto it = feature.find("id"); it != feature.end())
            if (auto id = parse_id(*it)) return *id;
        if (props.is_object())
            if (const auto it = props.find("road_id"); it != props.end())
                if (auto id = parse_id(*it)) return *id;
        return static_cast<std::int64_t>(index);
    }

    // Cuts one line into its runs of consecutive positions inside the area filter (as read_roads cuts ways).
    void add_line(const Road& tagged, const std::vector<geo::LatLon>& line) {
        Road part = tagged;
        auto flush = [&] {
            if (part.node_ids.size() >= 2) out.roads.push_back(part);
            part.node_ids.clear();
            part.geometry.clear();
        };
        for (const geo::LatLon& p : line) {
            if ((options.bbox && !options.bbox->contains(p)) || (options.polygon && !options.polygon->contains(p))) {
                flush();
                continue;
            }
            const std::int64_t node =
                node_of.try_emplace({p.lon_deg, p.lat_deg}, static_cast<std::int64_t>(node_of.size()) + 1)
                    .first->second;
            if (!part.node_ids.empty() && part.node_ids.back() == node) continue;
            part.node_ids.push_back(node);
            part.geometry.push_back(p);
        }
        flush();
    }

    void feature(const json& f, std::size_t index) {
        if (!f.is_object()) {
            report(index, {{static_cast<std::int64_t>(index), "feature", "", "is not a JSON object"}});
            return;
        }
        const json& props = f.contains("properties") ? f["properties"] : json();
        const auto git = f.find("geometry");
        if (git == f.end() || !git->is_object()) return;  // null geometry: nothing to tile along
        const std::string type = git->value("type", "");
        if (type != "LineString" && type != "MultiLineString") return;  // points, areas: not centre lines

        Road road;
        road.way_id = way_id_of(f, props, index);
        std::vector<Problem> problems;
        std::map<std::string, std::string> renamed;
        const std::vector<Tag> tags = tags_of(props, road.way_id, renamed, problems);
        const std::size_t first_tag_problem = problems.size();
        parse_road_tags(tags, road, problems);
        for (std::size_t k = first_tag_problem; k < problems.size(); ++k)
            if (const auto it = renamed.find(problems[k].key); it != renamed.end()) problems[k].key = it->second;
        // A file of centre lines without classes (hand-drawn, other labelling tools) is all roads.
        if (road.highway.empty())
            road.highway = "road";
        else if (classes.count(road.highway) == 0)
            return;
        for (const Tag& t : tags)
            if (t.key == "area" && t.value == "yes") return;  // a highway area has no centre line

        const json coords = git->value("coordinates", json());
        std::vector<std::vector<geo::LatLon>> lines;
        std::string why;
        bool ok = true;
        if (type == "LineString") {
            if (auto l = parse_line(coords, why))
                lines.push_back(std::move(*l));
            else
                ok = false;
        } else if (!coords.is_array()) {
            ok = false;
            why = "coordinates is not an array of lines";
        } else {
            for (const json& c : coords) {
                auto l = parse_line(c, why);
                if (!l) {
                    ok = false;
                    break;
                }
                lines.push_back(std::move(*l));
            }
        }
        if (!ok) problems.push_back({road.way_id, type, "", why});
        report(index, problems);
        if (!ok) return;  // lenient: a line whose positions cannot be read is dropped whole
        for (const auto& line : lines) add_line(road, line);
    }
};

void read_document(const json& doc, const std::string& path, const ReadOptions& options, RoadSet& out) {
    if (!doc.is_object()) throw Error(path + ": not a GeoJSON object");
    check_crs(doc, path);
    const std::string type = doc.value("type", "");
    json single;
    const json* features = nullptr;
    if (type == "FeatureCollection") {
        const auto it = doc.find("features");
        if (it == doc.end() || !it->is_array()) throw Error(path + ": FeatureCollection without a features array");
        features = &*it;
    } else if (type == "Feature") {
        single = json::array({doc});
        features = &single;
    } else {
        throw Error(path + ": GeoJSON type \"" + type + "\" is not a FeatureCollection or Feature of road lines");
    }
    Reader reader{path, options, out};
    for (std::size_t i = 0; i < features->size(); ++i) reader.feature((*features)[i], i + 1);
}

}  // namespace

RoadSet read_geojson_roads(const std::string& path, const ReadOptions& options) {
    RoadSet out;
    out.file = path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": cannot open: no such file");
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": cannot open: not a regular file");
    std::ifstream in(path, std::ios::binary);
    if (!in.good()) throw Error(path + ": cannot open: not readable");
    json doc;
    try {
        doc = json::parse(in);
    } catch (const json::exception& e) {
        throw Error(path + ": not valid JSON (truncated or corrupt file?): " + one_line(e.what()));
    }
    try {
        read_document(doc, path, options, out);
    } catch (const json::exception& e) {  // a member of the wrong JSON type somewhere
        throw Error(path + ": malformed GeoJSON: " + one_line(e.what()));
    }
    detail::require_roads(out, path, "road lines (LineString / MultiLineString)", options);
    return out;
}

RoadSet read_any_roads(const std::string& path, const ReadOptions& options) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".geojson" || ext == ".json") return read_geojson_roads(path, options);
    return read_roads(path, options);
}

}  // namespace host::osm
