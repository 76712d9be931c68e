// Lanelet2 OSM XML: reader (ways as line strings, type=lanelet relations as lanes) and writer.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <unordered_map>

#include "host/hdmap/detail.h"
#include "host/hdmap/io.h"
#include "host/hdmap/xml.h"

namespace host::hdmap {
namespace {

using Tags = std::map<std::string, std::string, std::less<>>;

struct Way {
    std::vector<long long> nodes;
    Tags tags;
    int line = 0;
};

std::string tag(const Tags& tags, const std::string& key) {
    auto it = tags.find(key);
    return it == tags.end() ? std::string() : it->second;
}

Tags tags_of(const xml::Element& e) {
    Tags tags;
    for (const xml::Element& c : e.children) {
        if (c.name != "tag") continue;
        const std::string* k = c.attribute("k");
        const std::string* v = c.attribute("v");
        if (k && v) tags[*k] = *v;
    }
    return tags;
}

// Lanelet2's tagging (lanelet2_core AttributeValue): painted lines are line_thin / line_thick with a subtype
// saying the dash pattern, colour white unless tagged; edges without paint are curbstone / road_border & co.
BoundaryType lanelet2_type(const Tags& tags) {
    if (auto t = boundary_type_from_string(tag(tags, "sio:type"))) return *t;  // our own writer's exact type
    const std::string type = tag(tags, "type");
    const std::string subtype = tag(tags, "subtype");
    const bool yellow = tag(tags, "color") == "yellow";
    if (type == "line_thin" || type == "line_thick") {
        if (subtype == "dashed" || subtype == "dashed_dashed")
            return yellow ? BoundaryType::kYellowBroken : BoundaryType::kWhiteBroken;
        if (subtype == "solid") return yellow ? BoundaryType::kYellowSolid : BoundaryType::kWhiteSolid;
        // Double and mixed lines have a solid side: white ones are learnt as solid, yellow ones are a double.
        if (subtype == "solid_solid" || subtype == "solid_dashed" || subtype == "dashed_solid")
            return yellow ? BoundaryType::kDoubleYellow : BoundaryType::kWhiteSolid;
        return BoundaryType::kUnknown;
    }
    if (type == "curbstone" || type == "road_border" || type == "wall" || type == "fence" || type == "guard_rail")
        return BoundaryType::kCurb;
    if (type == "virtual") return BoundaryType::kNone;
    return BoundaryType::kUnknown;
}

bool parse_ll(const std::string* s, long long& v) {
    if (s == nullptr) return false;
    const auto res = std::from_chars(s->data(), s->data() + s->size(), v);
    return res.ec == std::errc() && res.ptr == s->data() + s->size();
}

// Lanelet2's signedDistance sign (lanelet2_core geometry): > 0 where p lies left of the line at its closest
// segment, in a local equirectangular plane (only the sign is needed).
double side_of(const std::vector<geo::LatLon>& line, const geo::LatLon& p) {
    const double k = std::cos(line.front().lat_deg * M_PI / 180.0);
    auto xy = [&](const geo::LatLon& q) { return Eigen::Vector2d(q.lon_deg * k, q.lat_deg); };
    const Eigen::Vector2d x = xy(p);
    double best = 1e300, sign = 0.0;
    for (std::size_t i = 1; i < line.size(); ++i) {
        const Eigen::Vector2d a = xy(line[i - 1]), e = xy(line[i]) - a;
        const double len2 = e.squaredNorm();
        const double t = len2 > 0 ? std::clamp((x - a).dot(e) / len2, 0.0, 1.0) : 0.0;
        const double d = (a + t * e - x).squaredNorm();
        if (d < best) best = d, sign = e.x() * (x - a).y() - e.y() * (x - a).x();
    }
    return sign;
}

// Which bounds a lanelet's driving direction inverts, as Lanelet2's loader decides (geometry::align): the left
// bound is inverted unless the right bound's middle point lies on its right, then the right bound unless the
// left one's middle lies on its left. A line shared by two opposite lanes is thus one bound of each, either way.
std::pair<bool, bool> align(const std::vector<geo::LatLon>& left, const std::vector<geo::LatLon>& right) {
    if (left.size() < 2 || right.size() < 2) return {false, false};
    auto middle = [](const std::vector<geo::LatLon>& l) {
        if (l.size() > 2) return l[l.size() / 2];
        return geo::LatLon{0.5 * (l.front().lat_deg + l.back().lat_deg), 0.5 * (l.front().lon_deg + l.back().lon_deg)};
    };
    const bool flip_left = !(side_of(left, middle(right)) < 0);
    std::vector<geo::LatLon> l = left;
    if (flip_left) std::reverse(l.begin(), l.end());
    const bool flip_right = !(side_of(right, middle(l)) > 0);
    return {flip_left, flip_right};
}

// "sio-mapper ... origin lat=<deg> lon=<deg>" written by write_lanelet2.
std::optional<geo::LatLon> origin_from_comments(const std::vector<std::string>& comments) {
    static const std::regex kOrigin(R"(origin lat=([-+0-9.eE]+) lon=([-+0-9.eE]+))");
    for (const std::string& c : comments) {
        std::smatch m;
        if (c.find("sio-mapper") != std::string::npos && std::regex_search(c, m, kOrigin)) {
            geo::LatLon o;
            if (detail::parse_double(m[1].str(), o.lat_deg) && detail::parse_double(m[2].str(), o.lon_deg)) return o;
        }
    }
    return std::nullopt;
}

}  // namespace

Map read_lanelet2(const std::string& path, const ReadOptions& opt_in) {
    detail::Problems problems(path, opt_in.lenient);
    const xml::Document doc = xml::parse(read_text_file(path), path);
    if (doc.root.name != "osm") problems.fail("root element is <" + doc.root.name + ">, not <osm>");
    ReadOptions opt = opt_in;
    if (!opt.origin) opt.origin = origin_from_comments(doc.comments);

    std::unordered_map<long long, geo::LatLon> nodes;
    std::unordered_map<long long, Way> ways;
    std::vector<long long> way_order;  // file order, so that the output does not depend on hashing
    std::vector<const xml::Element*> lanelets;
    for (const xml::Element& e : doc.root.children) {
        long long id = 0;
        if (e.name != "node" && e.name != "way" && e.name != "relation") continue;
        if (!parse_ll(e.attribute("id"), id)) {
            problems.report("line " + std::to_string(e.line) + ": <" + e.name + "> without a valid id");
            continue;
        }
        if (e.name == "node") {
            geo::LatLon p;
            const std::string* lat = e.attribute("lat");
            const std::string* lon = e.attribute("lon");
            if (!lat || !lon || !detail::parse_double(*lat, p.lat_deg) || !detail::parse_double(*lon, p.lon_deg) ||
                std::abs(p.lat_deg) > 90.0 || std::abs(p.lon_deg) > 180.0) {
                problems.report("line " + std::to_string(e.line) + ": node " + std::to_string(id) +
                                " has no valid lat/lon");
                continue;
            }
            nodes[id] = p;
        } else if (e.name == "way") {
            Way w;
            w.line = e.line;
            w.tags = tags_of(e);
            for (const xml::Element& c : e.children) {
                long long ref = 0;
                if (c.name == "nd" && parse_ll(c.attribute("ref"), ref)) w.nodes.push_back(ref);
            }
            if (ways.try_emplace(id, std::move(w)).second) way_order.push_back(id);
        } else if (tag(tags_of(e), "type") == "lanelet") {
            lanelets.push_back(&e);
        }
    }

    detail::WgsMap wgs;
    wgs.source_crs = "WGS84 lat/lon on every node (Lanelet2 OSM)";
    std::unordered_map<long long, int> boundary_of_way;
    std::vector<std::vector<long long>> boundary_nodes;
    auto add_way = [&](long long way_id) -> int {
        if (auto it = boundary_of_way.find(way_id); it != boundary_of_way.end()) return it->second;
        auto wit = ways.find(way_id);
        if (wit == ways.end()) return -1;
        const Way& w = wit->second;
        Boundary b;
        b.source_id = tag(w.tags, "sio:source_id");
        if (b.source_id.empty()) b.source_id = std::to_string(way_id);
        b.type = lanelet2_type(w.tags);
        b.road_id = tag(w.tags, "sio:road_id");
        if (!detail::parse_double(tag(w.tags, "sio:confidence"), b.confidence)) b.confidence = 1.0;
        std::vector<geo::LatLon> pts;
        for (long long n : w.nodes) {
            auto nit = nodes.find(n);
            if (nit == nodes.end()) {
                problems.report("way " + b.source_id + " refers to a missing node " + std::to_string(n));
                continue;
            }
            pts.push_back(nit->second);
        }
        const int index = static_cast<int>(wgs.boundaries.size());
        boundary_of_way[way_id] = index;
        wgs.boundaries.push_back(std::move(b));
        wgs.points.push_back(std::move(pts));
        boundary_nodes.push_back(w.nodes);
        return index;
    };

    // Oriented end nodes of each lane, its bounds turned into its driving direction as Lanelet2 turns them.
    struct Ends {
        long long left0, left1, right0, right1;
    };
    std::vector<Ends> ends;
    for (const xml::Element* rel : lanelets) {
        Lane lane;
        const Tags rel_tags = tags_of(*rel);
        lane.source_id = tag(rel_tags, "sio:source_id");
        if (lane.source_id.empty()) lane.source_id = *rel->attribute("id");
        lane.road_id = tag(rel_tags, "sio:road_id");
        lane.kind = tag(rel_tags, "subtype");
        lane.is_intersection = tag(rel_tags, "sio:intersection") == "yes";
        for (const xml::Element& m : rel->children) {
            long long ref = 0;
            const std::string* role = m.attribute("role");
            const std::string* type = m.attribute("type");
            if (m.name != "member" || !role || !type || *type != "way" || !parse_ll(m.attribute("ref"), ref)) continue;
            if (*role != "left" && *role != "right") continue;
            const int b = add_way(ref);
            if (b < 0) {
                problems.report("lanelet " + lane.source_id + " refers to a missing way " + std::to_string(ref));
                continue;
            }
            (*role == "left" ? lane.left : lane.right).push_back(b);
        }
        if (lane.left.size() != 1 || lane.right.size() != 1) {
            problems.report("lanelet " + lane.source_id + " lacks one left and one right way");
            ends.push_back({-1, -2, -3, -4});
        } else {
            const auto& l = boundary_nodes[static_cast<std::size_t>(lane.left[0])];
            const auto& r = boundary_nodes[static_cast<std::size_t>(lane.right[0])];
            Ends e{-1, -2, -3, -4};
            if (!l.empty() && !r.empty()) {
                const auto& lp = wgs.points[static_cast<std::size_t>(lane.left[0])];
                const auto& rp = wgs.points[static_cast<std::size_t>(lane.right[0])];
                const auto [flip_left, flip_right] = align(lp, rp);
                e = {flip_left ? l.back() : l.front(), flip_left ? l.front() : l.back(),
                     flip_right ? r.back() : r.front(), flip_right ? r.front() : r.back()};
            }
            ends.push_back(e);
        }
        wgs.lanes.push_back(std::move(lane));
    }
    // Lanelet2 stores no successors (its routing graph derives them): B follows A where both of A's end
    // nodes are B's start nodes.
    std::map<std::pair<long long, long long>, std::vector<int>> by_start;
    for (std::size_t i = 0; i < ends.size(); ++i)
        by_start[{ends[i].left0, ends[i].right0}].push_back(static_cast<int>(i));
    for (std::size_t i = 0; i < ends.size(); ++i) {
        auto it = by_start.find({ends[i].left1, ends[i].right1});
        if (it == by_start.end()) continue;
        for (int j : it->second) {
            if (j != static_cast<int>(i)) wgs.lanes[i].successors.push_back(j);
        }
    }
    // Painted lines that bound no lanelet are still lane markings; so are our own writer's boundaries.
    for (long long id : way_order) {
        const Way& w = ways.at(id);
        const std::string type = tag(w.tags, "type");
        if (type == "line_thin" || type == "line_thick" || w.tags.count("sio:type") > 0) add_way(id);
    }
    return detail::finish(std::move(wgs), opt, problems);
}

namespace {

// Ids 1, 2, ... of distinct points in the order first inserted; points are the same when their coordinates
// compare equal (as std::map's order had it: -0 and +0 are one point). Open addressing over indices into the
// points, at most half full.
class ExactPointIds {
public:
    explicit ExactPointIds(std::size_t max_points) {
        std::size_t cap = 16;
        while (cap < 2 * max_points) cap *= 2;
        slots_.assign(cap, kEmpty);
        points_.reserve(max_points);
    }
    // The point's id, and whether it is new.
    std::pair<long long, bool> insert(const Eigen::Vector2d& p) {
        const std::size_t mask = slots_.size() - 1;
        for (std::size_t k = hash(p) & mask;; k = (k + 1) & mask) {
            if (slots_[k] == kEmpty) {
                slots_[k] = static_cast<uint32_t>(points_.size());
                points_.push_back(p);
                return {static_cast<long long>(points_.size()), true};
            }
            const Eigen::Vector2d& q = points_[slots_[k]];
            if (q.x() == p.x() && q.y() == p.y()) return {static_cast<long long>(slots_[k]) + 1, false};
        }
    }
    std::size_t size() const { return points_.size(); }

private:
    static constexpr uint32_t kEmpty = 0xffffffffu;
    static std::size_t hash(const Eigen::Vector2d& p) {
        // + 0.0 makes -0 into +0, so that equal coordinates hash alike.
        const uint64_t x = std::bit_cast<uint64_t>(p.x() + 0.0), y = std::bit_cast<uint64_t>(p.y() + 0.0);
        return static_cast<std::size_t>(mix(x ^ mix(y)));
    }
    static uint64_t mix(uint64_t z) {  // splitmix64's finaliser: every input bit reaches the low bits
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }
    std::vector<uint32_t> slots_;
    std::vector<Eigen::Vector2d> points_;
};

}  // namespace

void write_lanelet2(const Map& map, std::ostream& out) {
    const geo::LocalFrame frame = map.frame();
    char buf[160];
    // Nodes are shared where boundaries share an exact point, so the lanelet topology survives. Ids in the order
    // the points are first seen; found through a hash table (an ordered map of 3 M points was the export's one
    // n log n step, 4x of linear from 10 to 300 km of road).
    std::vector<std::vector<long long>> way_nodes(map.boundaries.size());
    std::size_t points = 0;
    for (const Boundary& b : map.boundaries) {
        if (b.points_local.size() < 2)
            throw Error("Lanelet2 export: boundary '" + b.source_id + "' has fewer than 2 points");
        points += b.points_local.size();
    }
    out << "<?xml version='1.0' encoding='UTF-8'?>\n";
    std::snprintf(buf, sizeof buf, "%.12f lon=%.12f", map.crs.origin.lat_deg, map.crs.origin.lon_deg);
    out << "<!-- sio-mapper lane map; projection origin lat=" << buf
        << " (local transverse Mercator, x east, y north; host::geo::LocalFrame) -->\n";
    out << "<osm version='0.6' generator='sio-mapper'>\n";
    ExactPointIds node_ids(points);
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        for (const Eigen::Vector2d& p : map.boundaries[i].points_local) {
            const auto [id, inserted] = node_ids.insert(p);
            if (inserted) {
                const geo::LatLon ll = frame.to_wgs84(p);
                std::snprintf(buf, sizeof buf, "lat='%.12f' lon='%.12f'", ll.lat_deg, ll.lon_deg);
                out << "  <node id='" << id << "' visible='true' version='1' " << buf << " />\n";
            }
            way_nodes[i].push_back(id);
        }
    }
    const long long next_id = static_cast<long long>(node_ids.size()) + 1;
    auto tag_line = [&](const char* k, std::string_view v) {
        out << "    <tag k='" << k << "' v='" << xml::escape(v) << "' />\n";
    };
    const long long first_way = next_id;
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        const Boundary& b = map.boundaries[i];
        out << "  <way id='" << first_way + static_cast<long long>(i) << "' visible='true' version='1'>\n";
        for (long long n : way_nodes[i]) out << "    <nd ref='" << n << "' />\n";
        switch (b.type) {
            case BoundaryType::kWhiteBroken:
                tag_line("type", "line_thin");
                tag_line("subtype", "dashed");
                break;
            case BoundaryType::kWhiteSolid:
                tag_line("type", "line_thin");
                tag_line("subtype", "solid");
                break;
            case BoundaryType::kYellowSolid:
                tag_line("type", "line_thin");
                tag_line("subtype", "solid");
                break;
            case BoundaryType::kYellowBroken:
                tag_line("type", "line_thin");
                tag_line("subtype", "dashed");
                break;
            case BoundaryType::kDoubleYellow:
                tag_line("type", "line_thin");
                tag_line("subtype", "solid_solid");
                break;
            case BoundaryType::kNone: tag_line("type", "virtual"); break;
            case BoundaryType::kCurb: tag_line("type", "curbstone"); break;
            case BoundaryType::kUnknown: break;
        }
        if (!color_name(b.type).empty()) tag_line("color", color_name(b.type));
        tag_line("sio:type", to_string(b.type));
        std::snprintf(buf, sizeof buf, "%.6g", b.confidence);
        tag_line("sio:confidence", buf);
        if (!b.road_id.empty()) tag_line("sio:road_id", b.road_id);
        if (!b.source_id.empty()) tag_line("sio:source_id", b.source_id);
        out << "  </way>\n";
    }
    // Lanelet2 needs exactly one left and one right line string: lanes with split sides are not written.
    long long rel_id = first_way + static_cast<long long>(map.boundaries.size());
    for (const Lane& lane : map.lanes) {
        if (lane.left.size() != 1 || lane.right.size() != 1) continue;
        out << "  <relation id='" << rel_id++ << "' visible='true' version='1'>\n";
        out << "    <member type='way' ref='" << first_way + lane.left[0] << "' role='left' />\n";
        out << "    <member type='way' ref='" << first_way + lane.right[0] << "' role='right' />\n";
        tag_line("type", "lanelet");
        tag_line("subtype", "road");
        tag_line("location", "urban");
        tag_line("one_way", "yes");
        if (!lane.road_id.empty()) tag_line("sio:road_id", lane.road_id);
        if (!lane.source_id.empty()) tag_line("sio:source_id", lane.source_id);
        if (lane.is_intersection) tag_line("sio:intersection", "yes");
        out << "  </relation>\n";
    }
    out << "</osm>\n";
}

std::string to_lanelet2(const Map& map) {
    std::ostringstream out;
    write_lanelet2(map, out);
    return out.str();
}

void write_lanelet2(const Map& map, const std::string& path) { detail::write_text_file(path, to_lanelet2(map)); }

}  // namespace host::hdmap
