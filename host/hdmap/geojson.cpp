// The project's GeoJSON (RFC 7946): a FeatureCollection of LineString boundaries in WGS84 lon/lat, with the
// local frame, the source CRS and the lanes as foreign members (RFC 7946 section 6.1).
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/hdmap/detail.h"
#include "host/hdmap/io.h"
#include "host/hdmap/json_writer.h"

namespace host::hdmap {
namespace {

// 1e-9 degree is 0.1 mm on the ground: far below every map's accuracy, and it keeps files small.
double round_deg(double deg) { return std::round(deg * 1e9) / 1e9; }

nlohmann::json index_list(const std::vector<int>& ids) {
    nlohmann::json a = nlohmann::json::array();
    for (int id : ids) a.push_back(id);
    return a;
}

BoundaryType type_of(const nlohmann::json& props) {
    if (props.contains("type") && props["type"].is_string()) {
        if (auto t = boundary_type_from_string(props["type"].get<std::string>())) return *t;
    }
    // Other producers may give only the paper's class.
    if (props.contains("class") && props["class"].is_number_integer()) {
        switch (props["class"].get<int>()) {
            case 0: return BoundaryType::kWhiteBroken;
            case 1: return BoundaryType::kWhiteSolid;
            case 2: return BoundaryType::kYellowSolid;
            default: break;
        }
    }
    return BoundaryType::kUnknown;
}

std::string string_or_empty(const nlohmann::json& props, const char* key) {
    if (!props.contains(key) || props[key].is_null()) return {};
    return props[key].is_string() ? props[key].get<std::string>() : props[key].dump();
}

}  // namespace

void write_geojson(const Map& map, std::ostream& out) {
    for (const Boundary& b : map.boundaries)  // before writing anything: no half-written file
        if (b.points_local.size() < 2)
            throw Error("GeoJSON export: boundary '" + b.source_id + "' has fewer than 2 points (RFC 7946 3.1.4)");
    const geo::LocalFrame frame = map.frame();
    // The document as {"features", "sio:lanes", "sio:origin", "sio:source_crs", "type"} dumped with indent 1 (the
    // keys in nlohmann's order), one feature and one lane at a time (json_writer.h).
    JsonWriter doc(out, 1, 0, true);
    doc.key("features");
    JsonWriter features = doc.open_child(false);
    for (const Boundary& b : map.boundaries) {
        nlohmann::json coords = nlohmann::json::array();
        for (const Eigen::Vector2d& p : b.points_local) {
            const geo::LatLon ll = frame.to_wgs84(p);
            coords.push_back({round_deg(ll.lon_deg), round_deg(ll.lat_deg)});
        }
        nlohmann::json props;
        props["type"] = std::string(to_string(b.type));
        const auto cls = b.lane_class();
        props["class"] = cls ? nlohmann::json(static_cast<int>(*cls)) : nlohmann::json(nullptr);
        props["color"] = color_name(b.type).empty() ? nlohmann::json(nullptr) : nlohmann::json(color_name(b.type));
        props["road_id"] = b.road_id;
        props["length_m"] = std::round(b.length_m() * 1e3) / 1e3;
        props["confidence"] = b.confidence;
        props["source_id"] = b.source_id;
        features.item();
        features.value({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", std::move(coords)}}},
                        {"properties", std::move(props)}});
    }
    features.close();
    doc.key("sio:lanes");
    JsonWriter lanes = doc.open_child(false);
    for (const Lane& lane : map.lanes) {
        nlohmann::json centre = nlohmann::json::array();
        for (const Eigen::Vector2d& p : lane.centerline_local) {
            const geo::LatLon ll = frame.to_wgs84(p);
            centre.push_back({round_deg(ll.lon_deg), round_deg(ll.lat_deg)});
        }
        lanes.item();
        lanes.value({{"id", lane.source_id},
                     {"centerline", std::move(centre)},
                     {"road_id", lane.road_id},
                     {"kind", lane.kind},
                     {"left", index_list(lane.left)},
                     {"right", index_list(lane.right)},
                     {"successors", index_list(lane.successors)},
                     {"is_intersection", lane.is_intersection}});
    }
    lanes.close();
    doc.key("sio:origin");
    doc.value({{"lat_deg", map.crs.origin.lat_deg}, {"lon_deg", map.crs.origin.lon_deg}});
    doc.key("sio:source_crs");
    doc.value(map.source_crs);
    doc.key("type");
    doc.value("FeatureCollection");
    doc.close();
}

std::string to_geojson(const Map& map) {
    std::ostringstream out;
    write_geojson(map, out);
    return out.str();
}

void write_geojson(const Map& map, const std::string& path) { detail::write_text_file(path, to_geojson(map)); }

Map from_geojson(const std::string& text, const std::string& name, const ReadOptions& opt_in) {
    detail::Problems problems(name, opt_in.lenient);
    ReadOptions opt = opt_in;
    detail::WgsMap wgs;
    try {
        const nlohmann::json doc = nlohmann::json::parse(text);
        if (!doc.is_object() || doc.value("type", "") != "FeatureCollection")
            problems.fail("not a GeoJSON FeatureCollection");
        if (!opt.origin && doc.contains("sio:origin")) {
            const auto& o = doc["sio:origin"];
            opt.origin = geo::LatLon{o.at("lat_deg").get<double>(), o.at("lon_deg").get<double>()};
        }
        wgs.source_crs = doc.value("sio:source_crs", std::string("WGS84 (GeoJSON)"));
        // feature index -> first boundary index (a MultiLineString gives several boundaries).
        std::vector<std::vector<int>> boundaries_of_feature;
        const nlohmann::json& features = doc.at("features");
        for (std::size_t fi = 0; fi < features.size(); ++fi) {
            const nlohmann::json& f = features[fi];
            boundaries_of_feature.emplace_back();
            const nlohmann::json& geom = f.at("geometry");
            const std::string gtype = geom.is_object() ? geom.value("type", "") : "";
            std::vector<const nlohmann::json*> parts;
            if (gtype == "LineString") {
                parts.push_back(&geom.at("coordinates"));
            } else if (gtype == "MultiLineString") {
                for (const auto& part : geom.at("coordinates")) parts.push_back(&part);
            } else {
                problems.report("feature " + std::to_string(fi) + " is not a LineString (skipped)");
                continue;
            }
            const nlohmann::json props =
                f.contains("properties") && f["properties"].is_object() ? f["properties"] : nlohmann::json::object();
            for (const nlohmann::json* part : parts) {
                Boundary b;
                b.type = type_of(props);
                b.road_id = string_or_empty(props, "road_id");
                b.source_id = string_or_empty(props, "source_id");
                if (props.contains("confidence") && props["confidence"].is_number())
                    b.confidence = props["confidence"].get<double>();
                std::vector<geo::LatLon> pts;
                for (const auto& c : *part) {
                    const double lon = c.at(0).get<double>(), lat = c.at(1).get<double>();
                    if (std::abs(lat) > 90.0 || std::abs(lon) > 180.0)
                        problems.fail("feature " + std::to_string(fi) + " has a position outside lon/lat range");
                    pts.push_back({lat, lon});
                }
                boundaries_of_feature.back().push_back(static_cast<int>(wgs.boundaries.size()));
                wgs.boundaries.push_back(std::move(b));
                wgs.points.push_back(std::move(pts));
            }
        }
        auto remap = [&](const nlohmann::json& ids, std::vector<int>& out, std::size_t limit, bool features_ref) {
            for (const auto& v : ids) {
                const int id = v.get<int>();
                if (id < 0 || static_cast<std::size_t>(id) >= limit) {
                    problems.report("a lane refers to a missing " + std::string(features_ref ? "feature " : "lane ") +
                                    std::to_string(id));
                    continue;
                }
                if (!features_ref) {
                    out.push_back(id);
                } else {
                    for (int b : boundaries_of_feature[static_cast<std::size_t>(id)]) out.push_back(b);
                }
            }
        };
        if (doc.contains("sio:lanes")) {
            const auto& lanes = doc["sio:lanes"];
            for (const auto& l : lanes) {
                Lane lane;
                lane.source_id = string_or_empty(l, "id");
                lane.road_id = string_or_empty(l, "road_id");
                lane.kind = string_or_empty(l, "kind");
                lane.is_intersection = l.value("is_intersection", false);
                remap(l.value("left", nlohmann::json::array()), lane.left, features.size(), true);
                remap(l.value("right", nlohmann::json::array()), lane.right, features.size(), true);
                remap(l.value("successors", nlohmann::json::array()), lane.successors, lanes.size(), false);
                std::vector<geo::LatLon> centre;
                for (const auto& c : l.value("centerline", nlohmann::json::array()))
                    centre.push_back({c.at(1).get<double>(), c.at(0).get<double>()});
                wgs.centerlines.push_back(std::move(centre));
                wgs.lanes.push_back(std::move(lane));
            }
        }
    } catch (const nlohmann::json::exception& e) { problems.fail(std::string("malformed GeoJSON: ") + e.what()); }
    return detail::finish(std::move(wgs), opt, problems, /*allow_empty=*/true);
}

Map read_geojson(const std::string& path, const ReadOptions& opt) {
    return from_geojson(read_text_file(path), path, opt);
}

}  // namespace host::hdmap
