// Argoverse 2 log map JSON: lane_segments with left/right boundary polylines in the AV2 city frame.
// city frame -> WGS84 as av2-api does it: lat/lon = inverse UTM(UTM(city origin) + (x, y)) in the city's zone.
#include <algorithm>
#include <array>
#include <map>
#include <nlohmann/json.hpp>

#include "host/hdmap/detail.h"
#include "host/hdmap/io.h"

namespace host::hdmap {
namespace {

// av2-api src/av2/geometry/utm.py (CityName -> origin, zone); all are northern-hemisphere zones.
const std::array<Av2City, 6> kCities{{
    {"PIT", {40.44177902989321, -80.01294377242584}, 17},
    {"ATX", {30.27464237939507, -97.7404457407424}, 14},
    {"MIA", {25.77452579915163, -80.19656914449405}, 17},
    {"DTW", {42.29993066912924, -83.17555750783717}, 17},
    {"PAO", {37.416065, -122.13571963362166}, 10},
    {"WDC", {38.889377, -77.0355047439081}, 18},
}};

BoundaryType av2_mark_type(const std::string& mark) {
    static const std::map<std::string, BoundaryType> kTypes{
        {"DASHED_WHITE", BoundaryType::kWhiteBroken},
        {"DOUBLE_DASH_WHITE", BoundaryType::kWhiteBroken},
        {"SOLID_WHITE", BoundaryType::kWhiteSolid},
        {"DOUBLE_SOLID_WHITE", BoundaryType::kWhiteSolid},
        // A mixed line is solid on one side: it is painted as (and learnt as) a solid line.
        {"SOLID_DASH_WHITE", BoundaryType::kWhiteSolid},
        {"DASH_SOLID_WHITE", BoundaryType::kWhiteSolid},
        {"SOLID_YELLOW", BoundaryType::kYellowSolid},
        {"DASHED_YELLOW", BoundaryType::kYellowBroken},
        {"DOUBLE_DASH_YELLOW", BoundaryType::kYellowBroken},
        {"DOUBLE_SOLID_YELLOW", BoundaryType::kDoubleYellow},
        {"SOLID_DASH_YELLOW", BoundaryType::kDoubleYellow},
        {"DASH_SOLID_YELLOW", BoundaryType::kDoubleYellow},
        {"NONE", BoundaryType::kNone},
    };
    auto it = kTypes.find(mark);
    return it == kTypes.end() ? BoundaryType::kUnknown : it->second;
}

std::string id_string(const nlohmann::json& v) {
    return v.is_string() ? v.get<std::string>() : std::to_string(v.get<long long>());
}

}  // namespace

std::optional<Av2City> av2_city(const std::string& code) {
    for (const Av2City& c : kCities) {
        if (c.code == code) return c;
    }
    return std::nullopt;
}

std::optional<Av2City> av2_city_from_filename(const std::string& path) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    for (const Av2City& c : kCities) {
        // av2 names end "_PIT_city_47896.json"; the shared copies end "__ATX.json".
        if (name.find("_" + c.code + "_") != std::string::npos || name.find("_" + c.code + ".") != std::string::npos)
            return c;
    }
    return std::nullopt;
}

Map read_argoverse2(const std::string& path, const std::optional<Av2City>& city_in, const ReadOptions& opt) {
    detail::Problems problems(path, opt.lenient);
    const std::optional<Av2City> city = city_in ? city_in : av2_city_from_filename(path);
    if (!city) problems.fail("no Argoverse city code (PIT, ATX, MIA, DTW, PAO, WDC) in the file name");
    const std::string text = read_text_file(path);

    detail::WgsMap wgs;
    wgs.source_crs = "AV2 city frame " + city->code + " (UTM " + std::to_string(city->utm_zone) + "N)";
    const geo::UtmPoint origin_utm = geo::to_utm(city->origin, city->utm_zone);
    auto to_wgs84 = [&](const nlohmann::json& polyline) {
        std::vector<geo::LatLon> pts;
        for (const auto& p : polyline) {
            geo::UtmPoint u = origin_utm;
            u.easting_m += p.at("x").get<double>();
            u.northing_m += p.at("y").get<double>();
            pts.push_back(geo::from_utm(u));
        }
        return pts;
    };

    std::map<std::string, int> lane_index;
    std::vector<std::vector<std::string>> successor_ids;
    try {
        const nlohmann::json doc = nlohmann::json::parse(text);
        const nlohmann::json& segments = doc.at("lane_segments");
        if (!segments.is_object()) problems.fail("lane_segments is not an object");
        for (const auto& [key, seg] : segments.items()) {
            Lane lane;
            lane.source_id = seg.contains("id") ? id_string(seg["id"]) : key;
            lane.is_intersection = seg.value("is_intersection", false);
            lane.kind = seg.value("lane_type", std::string());
            for (const char* side : {"left", "right"}) {
                Boundary b;
                b.source_id = lane.source_id + "/" + side;
                b.type = av2_mark_type(seg.value(std::string(side) + "_lane_mark_type", std::string("UNKNOWN")));
                (side[0] == 'l' ? lane.left : lane.right).push_back(static_cast<int>(wgs.boundaries.size()));
                wgs.points.push_back(to_wgs84(seg.at(std::string(side) + "_lane_boundary")));
                wgs.boundaries.push_back(std::move(b));
            }
            std::vector<std::string> succ;
            if (seg.contains("successors") && seg["successors"].is_array()) {
                for (const auto& s : seg["successors"]) succ.push_back(id_string(s));
            }
            lane_index[lane.source_id] = static_cast<int>(wgs.lanes.size());
            successor_ids.push_back(std::move(succ));
            wgs.lanes.push_back(std::move(lane));
        }
    } catch (const nlohmann::json::exception& e) {
        problems.fail(std::string("malformed Argoverse map JSON: ") + e.what());
    } catch (const geo::Error& e) { problems.fail(std::string("coordinates out of range: ") + e.what()); }
    // Successors outside the log's map crop are normal in AV2 and are dropped silently.
    for (std::size_t i = 0; i < wgs.lanes.size(); ++i) {
        for (const std::string& s : successor_ids[i]) {
            auto it = lane_index.find(s);
            if (it != lane_index.end()) wgs.lanes[i].successors.push_back(it->second);
        }
    }
    Map map = detail::finish(std::move(wgs), opt, problems);
    merge_duplicate_boundaries(map);
    return map;
}

}  // namespace host::hdmap
