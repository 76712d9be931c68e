// OpenDRIVE .xodr reader: reference lines (host/hdmap/opendrive_geometry.h), laneOffset, lane sections with
// cubic widths, roadMarks per lane border, lane links; geoReference "+proj=tmerc|utm" to WGS84.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include "host/hdmap/detail.h"
#include "host/hdmap/io.h"
#include "host/hdmap/opendrive_geometry.h"
#include "host/hdmap/xml.h"

namespace host::hdmap {
namespace {

constexpr double kMaxRoadLength_m = 100000.0;

// A number for a message: "%g" (a corrupt one may be 1e300 or nan).
std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

struct Mark {
    double s = 0.0;  // absolute s along the road
    BoundaryType type = BoundaryType::kNone;
};

struct LaneRec {
    int id = 0;
    std::string type;
    std::vector<odr::Cubic> widths;  // s0 absolute
    std::vector<Mark> marks;
    std::vector<int> pred, succ;  // lane/link
};

struct Section {
    double s0 = 0.0, s1 = 0.0;
    LaneRec center;
    std::vector<LaneRec> left, right;  // left: ids 1, 2, ...; right: ids -1, -2, ...
};

struct RoadLink {
    std::string type, id;
    bool contact_end = false;
};

struct Road {
    std::string id, junction;
    double length_m = 0.0;
    bool lht = false;
    std::vector<odr::Geometry> geometries;
    std::vector<odr::Cubic> offsets;
    std::vector<Section> sections;
    std::optional<RoadLink> pred, succ;
};

// roadMark type x colour -> BoundaryType; no roadMark at all means no paint.
BoundaryType mark_type(const std::string& type, const std::string& color) {
    const bool yellow = color == "yellow";
    if (type == "solid") return yellow ? BoundaryType::kYellowSolid : BoundaryType::kWhiteSolid;
    if (type == "broken" || type == "broken broken" || type == "botts dots")
        return yellow ? BoundaryType::kYellowBroken : BoundaryType::kWhiteBroken;
    if (type == "solid solid" || type == "solid broken" || type == "broken solid")
        return yellow ? BoundaryType::kDoubleYellow : BoundaryType::kWhiteSolid;
    if (type == "none") return BoundaryType::kNone;
    if (type == "curb" || type == "edge" || type == "grass") return BoundaryType::kCurb;
    return BoundaryType::kUnknown;
}

class Parser {
public:
    Parser(detail::Problems& problems) : problems_(problems) {}

    double num(const xml::Element& e, const char* key, std::optional<double> fallback = std::nullopt) {
        const std::string* v = e.attribute(key);
        double out = 0.0;
        if (v != nullptr && detail::parse_double(*v, out) && std::isfinite(out)) return out;
        if (v == nullptr && fallback) return *fallback;
        problems_.fail("line " + std::to_string(e.line) + ": <" + e.name + "> has " + (v ? "a bad" : "no") + " '" +
                       key + "'");
    }
    std::string str(const xml::Element& e, const char* key) {
        const std::string* v = e.attribute(key);
        return v ? *v : std::string();
    }
    odr::Cubic cubic(const xml::Element& e, double s0) {
        return {s0, num(e, "a"), num(e, "b"), num(e, "c"), num(e, "d")};
    }

    odr::Geometry geometry(const xml::Element& g) {
        odr::Geometry out;
        out.s0_m = num(g, "s");
        out.start = {Eigen::Vector2d(num(g, "x"), num(g, "y")), num(g, "hdg")};
        out.length_m = num(g, "length");
        for (const xml::Element& c : g.children) {
            if (c.name == "line") {
                out.kind = odr::Geometry::Kind::kLine;
            } else if (c.name == "arc") {
                out.kind = odr::Geometry::Kind::kArc;
                out.curvature = num(c, "curvature");
            } else if (c.name == "spiral") {
                out.kind = odr::Geometry::Kind::kSpiral;
                out.curv_start = num(c, "curvStart");
                out.curv_end = num(c, "curvEnd");
            } else if (c.name == "poly3") {
                out.kind = odr::Geometry::Kind::kPoly3;
                out.a = num(c, "a"), out.b = num(c, "b"), out.c = num(c, "c"), out.d = num(c, "d");
            } else if (c.name == "paramPoly3") {
                out.kind = odr::Geometry::Kind::kParamPoly3;
                out.aU = num(c, "aU"), out.bU = num(c, "bU"), out.cU = num(c, "cU"), out.dU = num(c, "dU");
                out.aV = num(c, "aV"), out.bV = num(c, "bV"), out.cV = num(c, "cV"), out.dV = num(c, "dV");
                out.normalized_p = str(c, "pRange") == "normalized";
            }
        }
        return out;
    }

    LaneRec lane(const xml::Element& e, double section_s0) {
        LaneRec l;
        const double id = num(e, "id");
        // Checked as a double: casting 1e300 to int is undefined.
        if (!(std::abs(id) <= 1e6))
            problems_.fail("line " + std::to_string(e.line) + ": lane id " + fmt(id) + " out of range");
        l.id = static_cast<int>(id);
        l.type = str(e, "type");
        for (const xml::Element& c : e.children) {
            if (c.name == "width") {
                l.widths.push_back(cubic(c, section_s0 + num(c, "sOffset")));
            } else if (c.name == "border") {
                problems_.report("line " + std::to_string(c.line) + ": lane <border> records are not supported");
            } else if (c.name == "roadMark") {
                l.marks.push_back({section_s0 + num(c, "sOffset"), mark_type(str(c, "type"), str(c, "color"))});
            } else if (c.name == "link") {
                for (const xml::Element& k : c.children) {
                    if (k.name == "predecessor") l.pred.push_back(static_cast<int>(num(k, "id")));
                    if (k.name == "successor") l.succ.push_back(static_cast<int>(num(k, "id")));
                }
            }
        }
        auto by_s = [](const auto& x, const auto& y) { return x.s0 < y.s0; };
        std::stable_sort(l.widths.begin(), l.widths.end(), by_s);
        std::stable_sort(l.marks.begin(), l.marks.end(), [](const Mark& x, const Mark& y) { return x.s < y.s; });
        return l;
    }

    Road road(const xml::Element& r) {
        Road out;
        out.id = str(r, "id");
        out.junction = str(r, "junction");
        out.length_m = num(r, "length");
        // Bounded, so a corrupt length cannot make millions of samples per border (found by tests/fuzz,
        // fuzz_opendrive): the longest roads in real files are a few km.
        if (!(out.length_m >= 0.0 && out.length_m <= kMaxRoadLength_m))
            problems_.fail("line " + std::to_string(r.line) + ": road " + out.id + " has length " + fmt(out.length_m) +
                           " m, outside 0 .. 100000 m (corrupt?)");
        out.lht = str(r, "rule") == "LHT";
        if (const xml::Element* link = r.child("link")) {
            for (const xml::Element& k : link->children) {
                if (k.name != "predecessor" && k.name != "successor") continue;
                RoadLink rl{str(k, "elementType"), str(k, "elementId"), str(k, "contactPoint") == "end"};
                (k.name == "predecessor" ? out.pred : out.succ) = rl;
            }
        }
        if (const xml::Element* pv = r.child("planView")) {
            for (const xml::Element& g : pv->children) {
                if (g.name == "geometry") out.geometries.push_back(geometry(g));
            }
        }
        if (out.geometries.empty())
            problems_.fail("line " + std::to_string(r.line) + ": road " + out.id + " has no planView geometry");
        const xml::Element* lanes = r.child("lanes");
        if (lanes == nullptr) problems_.fail("line " + std::to_string(r.line) + ": road " + out.id + " has no <lanes>");
        for (const xml::Element& c : lanes->children) {
            if (c.name == "laneOffset") out.offsets.push_back(cubic(c, num(c, "s")));
            if (c.name != "laneSection") continue;
            Section sec;
            sec.s0 = num(c, "s");
            if (!(std::abs(sec.s0) <= kMaxRoadLength_m))
                problems_.fail("line " + std::to_string(c.line) + ": road " + out.id + " has a laneSection at s = " +
                               fmt(sec.s0) + " m, outside -100000 .. 100000 m (corrupt?)");
            for (const xml::Element& side : c.children) {
                for (const xml::Element& ln : side.children) {
                    if (ln.name != "lane") continue;
                    LaneRec l = lane(ln, sec.s0);
                    // Lanes are found by id and side (id > 0 left, < 0 right): a lane on the wrong side was looked
                    // up past its side's end (found by tests/fuzz, fuzz_opendrive: ASan).
                    if ((side.name == "left" && l.id <= 0) || (side.name == "right" && l.id >= 0))
                        problems_.fail("line " + std::to_string(ln.line) + ": road " + out.id + ": lane id " +
                                       std::to_string(l.id) + " in <" + side.name + ">");
                    if (side.name == "center")
                        sec.center = std::move(l);
                    else if (side.name == "left")
                        sec.left.push_back(std::move(l));
                    else if (side.name == "right")
                        sec.right.push_back(std::move(l));
                }
            }
            std::sort(sec.left.begin(), sec.left.end(), [](auto& x, auto& y) { return x.id < y.id; });
            std::sort(sec.right.begin(), sec.right.end(), [](auto& x, auto& y) { return x.id > y.id; });
            out.sections.push_back(std::move(sec));
        }
        std::stable_sort(out.offsets.begin(), out.offsets.end(), [](auto& x, auto& y) { return x.s0 < y.s0; });
        std::stable_sort(out.sections.begin(), out.sections.end(), [](auto& x, auto& y) { return x.s0 < y.s0; });
        for (std::size_t i = 0; i < out.sections.size(); ++i)
            out.sections[i].s1 = i + 1 < out.sections.size() ? out.sections[i + 1].s0 : out.length_m;
        return out;
    }

private:
    detail::Problems& problems_;
};

// Turns parsed roads into boundaries and lanes: samples every border of every lane section on one s grid.
class Builder {
public:
    Builder(const geo::TmercParams& tm, const OpenDriveOptions& opt, detail::WgsMap& wgs)
        : tm_(tm), opt_(opt), wgs_(wgs) {}

    void road(const Road& road) {
        const odr::ReferenceLine ref(road.geometries);
        for (std::size_t si = 0; si < road.sections.size(); ++si) section(road, ref, static_cast<int>(si));
    }

    void links(const std::vector<Road>& roads) {
        std::map<std::string, const Road*> by_id;
        for (const Road& r : roads) by_id[r.id] = &r;
        std::set<std::pair<int, int>> edges;
        for (const auto& [key, index_ref] : lane_index_) {
            // Plain copies: lambdas may not capture structured bindings before clang 16.
            const std::string road_id = std::get<0>(key);
            const int si = std::get<1>(key), lane_id = std::get<2>(key), index = index_ref;
            const Road& road = *by_id.at(road_id);
            const LaneRec& rec = lane_rec(road, si, lane_id);
            auto targets = [&](const std::vector<int>& ids, bool successor_side) {
                std::vector<int> out;
                const int nsec = static_cast<int>(road.sections.size());
                std::string r2 = road_id;
                int s2 = successor_side ? si + 1 : si - 1;
                if (s2 < 0 || s2 >= nsec) {
                    const std::optional<RoadLink>& link = successor_side ? road.succ : road.pred;
                    if (!link || link->type != "road" || by_id.count(link->id) == 0) return out;
                    r2 = link->id;
                    s2 = link->contact_end ? static_cast<int>(by_id.at(r2)->sections.size()) - 1 : 0;
                }
                for (int m : ids) {
                    auto it = lane_index_.find({r2, s2, m});
                    if (it != lane_index_.end()) out.push_back(it->second);
                }
                return out;
            };
            const bool forward = (lane_id < 0) != road.lht;
            for (int t : targets(rec.succ, true)) edges.insert(forward ? std::pair{index, t} : std::pair{t, index});
            for (int t : targets(rec.pred, false)) edges.insert(forward ? std::pair{t, index} : std::pair{index, t});
        }
        for (const auto& [from, to] : edges) wgs_.lanes[static_cast<std::size_t>(from)].successors.push_back(to);
    }

private:
    static const LaneRec& lane_rec(const Road& road, int si, int lane_id) {
        const Section& sec = road.sections.at(static_cast<std::size_t>(si));
        const auto& side = lane_id > 0 ? sec.left : sec.right;
        const auto it = std::find_if(side.begin(), side.end(), [&](const LaneRec& l) { return l.id == lane_id; });
        if (it == side.end()) throw std::logic_error("opendrive: lane index names a lane its road does not have");
        return *it;
    }

    // Sample positions: every record start inside the section, and a uniform split of the gaps between them.
    std::vector<double> grid(const Road& road, const Section& sec) const {
        std::vector<double> br{sec.s0, sec.s1};
        auto add = [&](double s) {
            if (s > sec.s0 && s < sec.s1) br.push_back(s);
        };
        for (const odr::Geometry& g : road.geometries) add(g.s0_m);
        for (const odr::Cubic& c : road.offsets) add(c.s0);
        for (const auto* side : {&sec.left, &sec.right}) {
            for (const LaneRec& l : *side) {
                for (const odr::Cubic& w : l.widths) add(w.s0);
                for (const Mark& m : l.marks) add(m.s);
            }
        }
        for (const Mark& m : sec.center.marks) add(m.s);
        std::sort(br.begin(), br.end());
        std::vector<double> s_grid;
        for (std::size_t i = 0; i + 1 < br.size(); ++i) {
            const double gap = br[i + 1] - br[i];
            if (gap < 1e-9) continue;
            const int n = std::max(1, static_cast<int>(std::ceil(gap / opt_.max_step_m)));
            for (int k = 0; k < n; ++k) s_grid.push_back(br[i] + gap * k / n);
        }
        s_grid.push_back(sec.s1);
        return s_grid;
    }

    geo::LatLon wgs(const odr::Pose& pose, double t_m) const {
        const Eigen::Vector2d n(-std::sin(pose.hdg_rad), std::cos(pose.hdg_rad));
        const Eigen::Vector2d q = pose.p + t_m * n;
        // A width or offset polynomial that overflows (b = 1e125) gives inf, and tmerc_reverse NaN, which escaped
        // later as a geo::Error without the file's name (found by tests/fuzz, fuzz_opendrive); caught in
        // read_opendrive and reported as the file's problem.
        if (!q.allFinite())
            throw geo::Error("a lane border " + std::to_string(t_m) +
                             " m from the reference line is not finite (a width or laneOffset polynomial overflows)");
        return geo::tmerc_reverse(tm_, q);
    }

    // The boundary pieces of one border (split where its roadMark changes), in +s order.
    std::vector<int> border(const Road& road, int si, const LaneRec& rec, const std::vector<double>& t) {
        std::vector<Mark> runs;
        if (rec.marks.empty() || rec.marks.front().s > s_.front() + 1e-9)
            runs.push_back({s_.front(), BoundaryType::kNone});
        for (const Mark& m : rec.marks) {
            if (!runs.empty() && runs.back().type == m.type) continue;
            if (!runs.empty() && m.s <= runs.back().s + 1e-9)
                runs.back().type = m.type;
            else
                runs.push_back(m);
        }
        std::vector<int> ids;
        for (std::size_t j = 0; j < runs.size(); ++j) {
            const double a = runs[j].s - 1e-9, b = j + 1 < runs.size() ? runs[j + 1].s + 1e-9 : s_.back() + 1;
            std::vector<geo::LatLon> pts;
            for (std::size_t i = 0; i < s_.size(); ++i) {
                if (s_[i] >= a && s_[i] <= b) pts.push_back(wgs(poses_[i], t[i]));
            }
            if (pts.size() < 2) continue;
            Boundary bd;
            bd.source_id = "road " + road.id + " section " + std::to_string(si) + " lane " + std::to_string(rec.id) +
                           (runs.size() > 1 ? " mark " + std::to_string(j) : "");
            bd.road_id = road.id;
            bd.type = runs[j].type;
            ids.push_back(static_cast<int>(wgs_.boundaries.size()));
            wgs_.boundaries.push_back(std::move(bd));
            wgs_.points.push_back(std::move(pts));
        }
        return ids;
    }

    void section(const Road& road, const odr::ReferenceLine& ref, int si) {
        const Section& sec = road.sections[static_cast<std::size_t>(si)];
        if (sec.s1 - sec.s0 < 1e-6) return;
        s_ = grid(road, sec);
        poses_.clear();
        std::vector<double> t0;
        for (double s : s_) {
            poses_.push_back(ref.at(s));
            t0.push_back(odr::eval_piecewise(road.offsets, s));
        }
        const std::vector<int> centre = border(road, si, sec.center, t0);
        for (const auto* side : {&sec.right, &sec.left}) {
            std::vector<double> t_inner = t0;
            std::vector<int> inner = centre;
            for (const LaneRec& rec : *side) {
                const double sign = rec.id > 0 ? 1.0 : -1.0;
                std::vector<double> t_outer(s_.size());
                for (std::size_t i = 0; i < s_.size(); ++i)
                    t_outer[i] = t_inner[i] + sign * odr::eval_piecewise(rec.widths, s_[i]);
                std::vector<int> outer = border(road, si, rec, t_outer);
                Lane lane;
                lane.source_id =
                    "road " + road.id + " section " + std::to_string(si) + " lane " + std::to_string(rec.id);
                lane.road_id = road.id;
                lane.kind = rec.type;
                lane.is_intersection = !road.junction.empty() && road.junction != "-1";
                // Travel direction: right lanes along +s under right-hand traffic. Left = the inner border.
                const bool forward = (rec.id < 0) != road.lht;
                lane.left = inner;
                lane.right = outer;
                std::vector<geo::LatLon> centreline;
                for (std::size_t i = 0; i < s_.size(); ++i)
                    centreline.push_back(wgs(poses_[i], 0.5 * (t_inner[i] + t_outer[i])));
                if (!forward) {
                    std::reverse(lane.left.begin(), lane.left.end());
                    std::reverse(lane.right.begin(), lane.right.end());
                    std::reverse(centreline.begin(), centreline.end());
                }
                if (road.lht) std::swap(lane.left, lane.right);
                lane_index_[{road.id, si, rec.id}] = static_cast<int>(wgs_.lanes.size());
                wgs_.lanes.push_back(std::move(lane));
                wgs_.centerlines.push_back(std::move(centreline));
                t_inner = std::move(t_outer);
                inner = std::move(outer);
            }
        }
    }

    geo::TmercParams tm_;
    const OpenDriveOptions& opt_;
    detail::WgsMap& wgs_;
    std::vector<double> s_;
    std::vector<odr::Pose> poses_;
    std::map<std::tuple<std::string, int, int>, int> lane_index_;
};

}  // namespace

Map read_opendrive(const std::string& path, const OpenDriveOptions& opt) {
    detail::Problems problems(path, opt.read.lenient);
    if (!(opt.max_step_m > 0.0)) problems.fail("max_step_m must be positive");
    const xml::Document doc = xml::parse(read_text_file(path), path);
    if (doc.root.name != "OpenDRIVE") problems.fail("root element is <" + doc.root.name + ">, not <OpenDRIVE>");
    detail::WgsMap wgs;
    geo::TmercParams tm;
    const xml::Element* header = doc.root.child("header");
    const xml::Element* geo_ref = header ? header->child("geoReference") : nullptr;
    if (geo_ref == nullptr) {
        // Without a geoReference the file's metres are kept: a k=1 tmerc at the requested origin (or 0, 0).
        problems.report("no header/geoReference: coordinates taken as metres of a local frame");
        if (opt.read.origin) tm.lat0_deg = opt.read.origin->lat_deg, tm.lon0_deg = opt.read.origin->lon_deg;
        wgs.source_crs = "local metres (no geoReference)";
    } else {
        wgs.source_crs = geo_ref->text;
        wgs.source_crs.erase(0, wgs.source_crs.find_first_not_of(" \t\r\n"));
        wgs.source_crs.erase(wgs.source_crs.find_last_not_of(" \t\r\n") + 1);
        try {
            tm = geo::parse_proj_tmerc(wgs.source_crs);
        } catch (const geo::Error& e) { problems.fail(std::string("unsupported geoReference: ") + e.what()); }
    }
    Parser parser(problems);
    std::vector<Road> roads;
    for (const xml::Element& e : doc.root.children) {
        if (e.name == "road") roads.push_back(parser.road(e));
    }
    if (roads.empty()) problems.fail("no <road> elements");
    // Lanes are keyed by road id: a second road of one id made links() look a lane up in the wrong road and read
    // past its lanes (found by tests/fuzz, fuzz_opendrive: ASan, heap use after free).
    std::set<std::string> ids;
    for (const Road& r : roads)
        if (!ids.insert(r.id).second) problems.fail("road id \"" + r.id + "\" is used by two roads");
    Builder builder(tm, opt, wgs);
    try {
        for (const Road& r : roads) builder.road(r);
    } catch (const geo::Error& e) { problems.fail(std::string("coordinates out of range: ") + e.what()); }
    builder.links(roads);
    return detail::finish(std::move(wgs), opt.read, problems);
}

}  // namespace host::hdmap
