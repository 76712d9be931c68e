// Tag parsing for roads: no libosmium here, so tests can drive it with plain (key, value) pairs.
#include "host/osm/osm.h"

#include <charconv>
#include <cmath>
#include <string_view>

namespace host::osm {
namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

// A lane count: a plain positive integer. "2;3" (one count per carriageway part) is not one number: we do not
// guess which applies, and report it.
std::optional<int> parse_lanes(std::string_view v) {
    v = trim(v);
    int n = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || end != v.data() + v.size() || n < 1 || n > 20) return std::nullopt;
    return n;
}

// A width in metres: "7", "7.5", "7.5 m", "7.5m". Other units (feet) are rare on roads and reported.
std::optional<double> parse_width(std::string_view v) {
    v = trim(v);
    if (!v.empty() && v.back() == 'm') v = trim(v.substr(0, v.size() - 1));
    double w = 0.0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), w);
    if (ec != std::errc() || end != v.data() + v.size() || !std::isfinite(w) || w <= 0.0 || w > 100.0) {
        return std::nullopt;
    }
    return w;
}

std::optional<Oneway> parse_oneway(std::string_view v) {
    v = trim(v);
    if (v == "yes" || v == "true" || v == "1") return Oneway::kForward;
    if (v == "-1" || v == "reverse") return Oneway::kBackward;
    if (v == "no" || v == "false" || v == "0") return Oneway::kNo;
    if (v == "reversible" || v == "alternating") return Oneway::kReversible;
    return std::nullopt;
}

}  // namespace

void parse_road_tags(const std::vector<Tag>& tags, Road& road, std::vector<Problem>& problems) {
    auto report = [&](const Tag& t, const char* what) { problems.push_back({road.way_id, t.key, t.value, what}); };
    auto lanes_into = [&](const Tag& t, std::optional<int>& out) {
        out = parse_lanes(t.value);
        if (!out) report(t, "not a lane count (an integer 1..20)");
    };
    std::optional<Oneway> oneway;
    for (const Tag& t : tags) {
        if (t.key == "highway") {
            road.highway = t.value;
        } else if (t.key == "name") {
            road.name = t.value;
        } else if (t.key == "lanes") {
            lanes_into(t, road.lanes);
        } else if (t.key == "lanes:forward") {
            lanes_into(t, road.lanes_forward);
        } else if (t.key == "lanes:backward") {
            lanes_into(t, road.lanes_backward);
        } else if (t.key == "width") {
            road.width_m = parse_width(t.value);
            if (!road.width_m) report(t, "not a width in metres (0 < w <= 100, optional unit m)");
        } else if (t.key == "oneway") {
            oneway = parse_oneway(t.value);
            if (!oneway) report(t, "not a oneway value (yes/true/1, -1/reverse, no/false/0, reversible)");
        } else if (t.key == "turn:lanes") {
            road.turn_lanes = t.value;
        } else if (t.key == "turn:lanes:forward") {
            road.turn_lanes_forward = t.value;
        } else if (t.key == "turn:lanes:backward") {
            road.turn_lanes_backward = t.value;
        } else if (t.key == "bridge") {
            road.bridge = trim(t.value) != "no";
        } else if (t.key == "tunnel") {
            road.tunnel = trim(t.value) != "no";
        } else if (t.key == "layer") {
            const std::string_view v = trim(t.value);
            int layer = 0;
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), layer);
            if (ec != std::errc() || end != v.data() + v.size() || layer < -5 || layer > 5)
                report(t, "not a layer (an integer -5..5)");
            else
                road.layer = layer;
        } else if (t.key == "junction") {
            road.roundabout = t.value == "roundabout" || t.value == "circular";
        }
    }
    // OSM's implied oneway (as routers such as OSRM apply it) when the tag is absent or unreadable.
    const bool implied = road.highway == "motorway" || road.highway == "motorway_link" || road.roundabout;
    road.oneway = oneway ? *oneway : (implied ? Oneway::kForward : Oneway::kNo);
}

std::vector<std::string> default_highway_classes() {
    return {"motorway",     "trunk",         "primary",    "secondary",    "tertiary",       "residential",
            "unclassified", "motorway_link", "trunk_link", "primary_link", "secondary_link", "tertiary_link"};
}

std::vector<std::string> paper_highway_classes() {
    return {"primary", "secondary", "residential", "tertiary", "trunk"};
}

bool Polygon::contains(const geo::LatLon& p) const {
    bool inside = false;
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const geo::LatLon& a = ring[i];
        const geo::LatLon& b = ring[j];
        if ((a.lat_deg > p.lat_deg) != (b.lat_deg > p.lat_deg)) {
            const double lon_cross =
                a.lon_deg + (p.lat_deg - a.lat_deg) / (b.lat_deg - a.lat_deg) * (b.lon_deg - a.lon_deg);
            if (p.lon_deg < lon_cross) inside = !inside;
        }
    }
    return inside;
}

double length_m(const std::vector<geo::LatLon>& geometry) {
    double sum = 0.0;
    for (std::size_t i = 1; i < geometry.size(); ++i) sum += geo::geodesic_distance_m(geometry[i - 1], geometry[i]);
    return sum;
}

}  // namespace host::osm
