#include "host/osm/osm.h"

#include <bzlib.h>
#include <gtest/gtest.h>

#include "temp_dir.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <iostream>
#include <numeric>
#include <sys/resource.h>
#include <unistd.h>

namespace fs = std::filesystem;
using host::osm::Oneway;
using host::osm::Road;

namespace {

const std::string kLiechtenstein =
    std::string(SIO_SHARED_DIR) + "/data/osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf";
const std::string kMunichDir = std::string(SIO_SHARED_DIR) + "/data/osm/munich";

struct TempDir : osm_test::TempDir {
    TempDir() : osm_test::TempDir("sio_osm_test_") {}
};

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string bzip2(const std::string& s) {
    std::string out(s.size() + s.size() / 100 + 600, '\0');
    auto n = static_cast<unsigned>(out.size());
    EXPECT_EQ(
        BZ2_bzBuffToBuffCompress(out.data(), &n, const_cast<char*>(s.data()), static_cast<unsigned>(s.size()), 9, 0, 0),
        BZ_OK);
    out.resize(n);
    return out;
}

// A hand-made network (node spacing ~11 m in latitude):
//   way 10 (primary, west-east):  1 - 2 - 3 - 4 - 5
//   way 11 (residential, south-north) crosses it at node 3:  6 - 3 - 7
//   way 12 (tertiary) a T from node 5 going north: 5 - 8 - 9
//   way 13 (residential) a loop: 20 - 21 - 22 - 20
//   way 14 (footway) is not a road and shares node 2.
std::string small_network_xml(const std::string& extra_way_tags = "") {
    std::string s = "<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='test'>\n";
    auto node = [&](int id, double lat, double lon) {
        s += "<node id='" + std::to_string(id) + "' lat='" + std::to_string(lat) + "' lon='" + std::to_string(lon) +
             "' version='1'/>\n";
    };
    for (int i = 1; i <= 5; ++i) node(i, 47.0, 9.5 + 0.0001 * i);
    node(6, 46.9999, 9.5003);
    node(7, 47.0001, 9.5003);
    node(8, 47.0001, 9.5005);
    node(9, 47.0002, 9.5005);
    node(20, 47.001, 9.501);
    node(21, 47.001, 9.5011);
    node(22, 47.0011, 9.5011);
    node(30, 47.0001, 9.5002);
    auto way = [&](int id, std::vector<int> nds, const std::string& tags) {
        s += "<way id='" + std::to_string(id) + "' version='1'>";
        for (int n : nds) s += "<nd ref='" + std::to_string(n) + "'/>";
        s += tags + "</way>\n";
    };
    way(10, {1, 2, 3, 4, 5},
        "<tag k='highway' v='primary'/><tag k='name' v='Hauptstrasse'/><tag k='lanes' v='4'/>"
        "<tag k='lanes:forward' v='2'/><tag k='lanes:backward' v='2'/><tag k='width' v='14 m'/>" +
            extra_way_tags);
    way(11, {6, 3, 7}, "<tag k='highway' v='residential'/><tag k='oneway' v='-1'/>");
    way(12, {5, 8, 9}, "<tag k='highway' v='tertiary'/><tag k='oneway' v='yes'/>");
    way(13, {20, 21, 22, 20}, "<tag k='highway' v='residential'/><tag k='junction' v='roundabout'/>");
    way(14, {2, 30}, "<tag k='highway' v='footway'/>");
    return s + "</osm>\n";
}

double total_length_m(const std::vector<Road>& roads) {
    double sum = 0.0;
    for (const Road& r : roads) sum += host::osm::length_m(r.geometry);
    return sum;
}

}  // namespace

TEST(OsmRead, LiechtensteinRoadCountAndLength) {
    if (!fs::exists(kLiechtenstein)) GTEST_SKIP() << "needs ../shared/data/osm/liechtenstein: absent";
    const host::osm::RoadSet set = host::osm::read_roads(kLiechtenstein);  // strict: the file has no bad tags
    const double length_m = total_length_m(set.roads);
    const host::osm::RoadGraph g = host::osm::build_road_graph(set.roads);
    std::cout << "liechtenstein: " << set.roads.size() << " roads, " << g.edges.size() << " edges, "
              << g.vertices.size() << " vertices, " << length_m / 1000.0 << " km\n";
    // Pinned against tests/host/osm/osm_reference.py (its own PBF decoder and Vincenty lengths, no libosmium):
    // "roads 1211 edges 2237 length_m 353144.037".
    EXPECT_EQ(set.roads.size(), 1211u);
    EXPECT_EQ(g.edges.size(), 2237u);
    EXPECT_NEAR(length_m, 353144.037, 0.05);
    // Plausibility: Liechtenstein (160 km^2) has a few hundred km of public roads.
    EXPECT_GT(length_m, 200e3);
    EXPECT_LT(length_m, 600e3);
    // Internal consistency: the edges partition the roads.
    double edge_sum_m = 0.0;
    for (const auto& e : g.edges) edge_sum_m += host::osm::length_m(e.geometry);
    EXPECT_NEAR(edge_sum_m, length_m, 1e-6 * length_m);
    const int degree_sum = std::accumulate(g.vertices.begin(), g.vertices.end(), 0,
                                           [](int s, const host::osm::Vertex& v) { return s + v.degree; });
    EXPECT_EQ(static_cast<std::size_t>(degree_sum), 2 * g.edges.size());
    for (const Road& r : set.roads) {
        ASSERT_EQ(r.node_ids.size(), r.geometry.size());
        ASSERT_GE(r.node_ids.size(), 2u);
        for (const auto& p : r.geometry) {
            ASSERT_TRUE(p.lat_deg > 47.0 && p.lat_deg < 47.3 && p.lon_deg > 9.4 && p.lon_deg < 9.7)
                << "way " << r.way_id;
        }
    }
}

TEST(OsmRead, TruncatedPbfGivesOneLineErrorNamingTheFile) {
    if (!fs::exists(kLiechtenstein)) GTEST_SKIP() << "needs ../shared/data/osm/liechtenstein: absent";
    const TempDir tmp;
    const std::string bytes = slurp(kLiechtenstein);
    const std::string path = tmp.write("truncated.osm.pbf", bytes.substr(0, bytes.size() / 2));
    try {
        host::osm::read_roads(path);
        FAIL() << "no error for a truncated file";
    } catch (const host::osm::Error& e) {
        const std::string msg = e.what();
        std::cout << msg << "\n";
        EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;
        EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
}

// libosmium's PBF parser left a corrupt file's descriptor open (found by fuzz_osm_pbf: "Too many open files" after
// ~12,000 inputs): after 50 failed reads no descriptor of the file is open.
TEST(OsmRead, CorruptPbfLeavesNoDescriptorOpen) {
    const TempDir tmp;
    // A blob header length of 10, then bytes that are no BlobHeader.
    const std::string path = tmp.write("corrupt.osm.pbf", std::string("\0\0\0\x0a", 4) + std::string(60, '\x7f'));
    const auto open_on_file = [&] {
        int n = 0;
        for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
            std::error_code ec;
            n += fs::read_symlink(e.path(), ec) == fs::canonical(path);
        }
        return n;
    };
    for (int i = 0; i < 50; ++i) {
        try {
            host::osm::read_roads(path);
            ADD_FAILURE() << "no error";
        } catch (const host::osm::Error& e) {
            // The parser's own error, not "no roads".
            EXPECT_NE(std::string(e.what()).find("cannot read OSM data"), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(open_on_file(), 0);
}

// Issue 28: a way of 10^6 nodes (OSM's API caps ways at 2000; a file can hold any count) reads, in bounded memory:
// one road with every node, and the process's peak resident memory stays under 1 GB (the file is ~50 MB).
TEST(OsmRead, WayOfAMillionNodesReadsInBoundedMemory) {
    const TempDir tmp;
    constexpr int kNodes = 1000000;
    std::string xml = "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n";
    xml.reserve(size_t(kNodes) * 56);
    char line[96];
    for (int i = 1; i <= kNodes; ++i) {
        // A straight line north, 1e-7 degrees (1.1 cm) per node: 11.1 km.
        std::snprintf(line, sizeof line, "<node id=\"%d\" lat=\"%.7f\" lon=\"11.5\"/>\n", i, 48.0 + i * 1e-7);
        xml += line;
    }
    xml += "<way id=\"1\">\n";
    for (int i = 1; i <= kNodes; ++i) {
        std::snprintf(line, sizeof line, "<nd ref=\"%d\"/>\n", i);
        xml += line;
    }
    xml += "<tag k=\"highway\" v=\"residential\"/>\n</way>\n</osm>\n";
    const std::string path = tmp.write("million.osm", xml);
    xml = std::string();
    const auto set = host::osm::read_roads(path);
    ASSERT_EQ(set.roads.size(), 1u);
    EXPECT_EQ(set.roads[0].geometry.size(), size_t(kNodes));
    EXPECT_NEAR(host::osm::length_m(set.roads[0].geometry), 11119.5, 15.0);
    rusage usage{};
    ASSERT_EQ(getrusage(RUSAGE_SELF, &usage), 0);
    EXPECT_LT(usage.ru_maxrss / 1024, 1024) << "peak resident memory in MB";
}

TEST(OsmRead, CorruptMissingAndRoadlessFilesGiveErrors) {
    const TempDir tmp;
    auto expect_error = [](const std::string& path, const std::string& what) {
        try {
            host::osm::read_roads(path);
            ADD_FAILURE() << "no error for " << path;
        } catch (const host::osm::Error& e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;
            EXPECT_NE(msg.find(what), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    };
    expect_error(tmp.write("garbage.osm.pbf", std::string(5000, '\x5a')), "corrupt");
    expect_error(tmp.write("garbage.osm", "<osm><node id='1' lat='1' lon="), "corrupt");
    expect_error(tmp.write("garbage.osm.bz2", "BZh91AY&SY not really"), "corrupt");
    expect_error((fs::temp_directory_path() / "sio_no_such_file.osm.pbf").string(), "no such file");
    expect_error(tmp.write("roads.txt", "hello"), "format");
    expect_error(tmp.write("paths.osm",
                           "<osm version='0.6'><node id='1' lat='47' lon='9'/><node id='2' lat='47.1' lon='9'/>"
                           "<way id='5'><nd ref='1'/><nd ref='2'/><tag k='highway' v='footway'/></way></osm>"),
                 "no roads");
}

TEST(OsmRead, MunichXmlFilesLoad) {
    if (!fs::exists(kMunichDir + "/munich.osm")) GTEST_SKIP() << "needs ../shared/data/osm/munich: absent";
    // Pinned against osm_reference.py (xml.etree + Vincenty), e.g. "roads 72 edges 93 length_m 9233.504".
    struct Expected {
        const char* file;
        std::size_t roads, edges;
        double length_m;
    };
    for (const Expected& e :
         {Expected{"munich.osm", 72, 93, 9233.504}, Expected{"haimhausen.osm", 93, 170, 18437.457},
          Expected{"garching_kreuzung.osm", 7, 7, 700.548}, Expected{"moosacher_lerchenauer.osm", 12, 12, 1347.685}}) {
        const auto set = host::osm::read_roads(kMunichDir + "/" + e.file);  // strict: no bad tags in these
        const auto g = host::osm::build_road_graph(set.roads);
        std::cout << e.file << ": " << set.roads.size() << " roads, " << g.edges.size() << " edges, "
                  << total_length_m(set.roads) << " m\n";
        EXPECT_EQ(set.roads.size(), e.roads) << e.file;
        EXPECT_EQ(g.edges.size(), e.edges) << e.file;
        EXPECT_NEAR(total_length_m(set.roads), e.length_m, 0.01) << e.file;
    }
}

TEST(OsmRead, SmallNetworkTagsAndJunctionSplitting) {
    const TempDir tmp;
    const std::string xml = small_network_xml();
    for (const std::string& path :
         {tmp.write("net.osm", xml).string(), tmp.write("net.osm.bz2", bzip2(xml)).string()}) {
        SCOPED_TRACE(path);
        const auto set = host::osm::read_roads(path);
        ASSERT_EQ(set.roads.size(), 4u);  // the footway is dropped
        const Road& main = set.roads[0];
        EXPECT_EQ(main.way_id, 10);
        EXPECT_EQ(main.highway, "primary");
        EXPECT_EQ(main.name, "Hauptstrasse");
        EXPECT_EQ(main.lanes, 4);
        EXPECT_EQ(main.lanes_forward, 2);
        EXPECT_EQ(main.lanes_backward, 2);
        ASSERT_TRUE(main.width_m.has_value());
        EXPECT_DOUBLE_EQ(*main.width_m, 14.0);
        EXPECT_EQ(main.oneway, Oneway::kNo);
        EXPECT_EQ(set.roads[1].oneway, Oneway::kBackward);
        EXPECT_EQ(set.roads[2].oneway, Oneway::kForward);
        EXPECT_EQ(set.roads[3].oneway, Oneway::kForward);  // implied by junction=roundabout
        EXPECT_TRUE(set.roads[3].roundabout);
        EXPECT_FALSE(main.roundabout);
        EXPECT_FALSE(set.roads[1].lanes.has_value());

        const auto g = host::osm::build_road_graph(set.roads);
        // Vertices: ends 1, 5, 6, 7, 9, the crossing 3, the loop's node 20 (node 2 is shared only with a footway).
        std::vector<std::int64_t> ids;
        for (const auto& v : g.vertices) ids.push_back(v.node_id);
        EXPECT_EQ(ids, (std::vector<std::int64_t>{1, 3, 5, 6, 7, 9, 20}));
        // Edges: 1-2-3, 3-4-5 | 6-3, 3-7 | 5-8-9 | 20-21-22-20.
        ASSERT_EQ(g.edges.size(), 6u);
        EXPECT_EQ(g.edges[0].node_ids, (std::vector<std::int64_t>{1, 2, 3}));
        EXPECT_EQ(g.edges[1].node_ids, (std::vector<std::int64_t>{3, 4, 5}));
        EXPECT_EQ(g.edges[2].node_ids, (std::vector<std::int64_t>{6, 3}));
        EXPECT_EQ(g.edges[3].node_ids, (std::vector<std::int64_t>{3, 7}));
        EXPECT_EQ(g.edges[4].node_ids, (std::vector<std::int64_t>{5, 8, 9}));
        EXPECT_EQ(g.edges[5].node_ids, (std::vector<std::int64_t>{20, 21, 22, 20}));
        EXPECT_EQ(g.vertices[*g.find_vertex(3)].degree, 4);
        EXPECT_EQ(g.vertices[*g.find_vertex(5)].degree, 2);
        EXPECT_EQ(g.vertices[*g.find_vertex(20)].degree, 2);
        EXPECT_EQ(g.edges[2].road, 1u);
        EXPECT_EQ(g.edges[2].from, *g.find_vertex(6));
        EXPECT_EQ(g.edges[2].to, *g.find_vertex(3));
        EXPECT_FALSE(g.find_vertex(2).has_value());
    }
}

namespace {

// The element lines of an OSM XML file rearranged by `order` (its header and footer kept).
std::string reorder_elements(const std::string& xml, const std::function<void(std::vector<std::string>&)>& order) {
    std::vector<std::string> lines;
    std::string head, tail;
    std::istringstream in(xml);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("<node", 0) == 0 || line.rfind("<way", 0) == 0)
            lines.push_back(line);
        else
            (lines.empty() ? head : tail).append(line).push_back('\n');
    }
    order(lines);
    std::string out = head;
    for (const auto& l : lines) out.append(l).push_back('\n');
    return out.append(tail);
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
}

// The same roads, in way id order (roads come in the file's way order, which a reordering may change).
void expect_same_roads(host::osm::RoadSet a, host::osm::RoadSet b) {
    ASSERT_EQ(a.roads.size(), b.roads.size());
    const auto by_id = [](const Road& x, const Road& y) { return x.way_id < y.way_id; };
    std::stable_sort(a.roads.begin(), a.roads.end(), by_id);
    std::stable_sort(b.roads.begin(), b.roads.end(), by_id);
    for (size_t i = 0; i < a.roads.size(); ++i) {
        SCOPED_TRACE("road " + std::to_string(i));
        EXPECT_EQ(a.roads[i].way_id, b.roads[i].way_id);
        EXPECT_EQ(a.roads[i].node_ids, b.roads[i].node_ids);
        ASSERT_EQ(a.roads[i].geometry.size(), b.roads[i].geometry.size());
        for (size_t k = 0; k < a.roads[i].geometry.size(); ++k) {
            EXPECT_EQ(a.roads[i].geometry[k].lat_deg, b.roads[i].geometry[k].lat_deg);
            EXPECT_EQ(a.roads[i].geometry[k].lon_deg, b.roads[i].geometry[k].lon_deg);
        }
    }
}

}  // namespace

// Overpass writes `(way(...);>;);out;` with every way before its nodes; JOSM saves in edit order, with negative
// ids for objects not yet uploaded. Each order reads as the sorted file does.
TEST(OsmRead, AnyElementOrderReadsAsTheSortedFile) {
    const TempDir tmp;
    const std::string xml = small_network_xml();
    const auto sorted = host::osm::read_roads(tmp.write("sorted.osm", xml));
    ASSERT_EQ(sorted.roads.size(), 4u);
    const auto ways_first = [](std::vector<std::string>& l) {
        std::stable_partition(l.begin(), l.end(), [](const std::string& s) { return s.rfind("<way", 0) == 0; });
    };
    const auto reversed = [](std::vector<std::string>& l) { std::reverse(l.begin(), l.end()); };
    const auto interleaved = [](std::vector<std::string>& l) {  // the second half first: nodes, ways, nodes
        std::rotate(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2), l.end());
    };
    const std::string overpass = reorder_elements(xml, ways_first);
    ASSERT_LT(overpass.find("<way"), overpass.find("<node"));
    expect_same_roads(sorted, host::osm::read_roads(tmp.write("overpass.osm", overpass)));
    expect_same_roads(sorted, host::osm::read_roads(tmp.write("overpass.osm.bz2", bzip2(overpass))));
    expect_same_roads(sorted, host::osm::read_roads(tmp.write("reversed.osm", reorder_elements(xml, reversed))));
    expect_same_roads(sorted, host::osm::read_roads(tmp.write("rotated.osm", reorder_elements(xml, interleaved))));

    // Negative ids (a JOSM save of new data), ways first.
    std::string josm = overpass;
    for (const char* id : {"1", "2", "3", "4", "5"}) {
        for (const char* attr : {"<node id='", "<nd ref='"}) {
            std::string from(attr), to(attr);
            from.append(id).push_back('\'');
            to.append("-").append(id).push_back('\'');
            replace_all(josm, from, to);
        }
    }
    const auto negative = host::osm::read_roads(tmp.write("josm.osm", josm));
    ASSERT_EQ(negative.roads.size(), 4u);
    EXPECT_EQ(negative.roads[0].node_ids, (std::vector<std::int64_t>{-1, -2, -3, -4, -5}));
    EXPECT_EQ(negative.roads[0].geometry.size(), 5u);
    EXPECT_EQ(negative.roads[0].geometry[2].lon_deg, sorted.roads[0].geometry[2].lon_deg);

    // A node absent from the file altogether is still the one-line error, whatever the order.
    std::string cut = overpass;
    cut.replace(cut.find("<nd ref='4'/>"), 13, "<nd ref='4'/><nd ref='999'/>");
    const std::string cut_path = tmp.write("cut-overpass.osm", cut);
    try {
        host::osm::read_roads(cut_path);
        ADD_FAILURE() << "strict mode accepted a missing node";
    } catch (const host::osm::Error& e) {
        EXPECT_EQ(std::string(e.what()), cut_path + ": way 10: node=999: node has no location in the file");
    }
}

// The real Overpass export shipped in ../shared (ways before nodes, as downloaded) reads without a sort step.
TEST(OsmRead, MiamiOverpassExportReadsUnsorted) {
    const std::string miami = std::string(SIO_SHARED_DIR) + "/data/osm/miami/miami-downtown-2024.osm";
    if (!fs::exists(miami)) GTEST_SKIP() << "needs ../shared/data/osm/miami: absent";
    const auto set = host::osm::read_roads(miami);
    EXPECT_TRUE(set.problems.empty());
    EXPECT_EQ(set.roads.size(), 615u);  // every highway way of the file (grep -c): all are mapped classes
    size_t with_lanes = 0;
    for (const Road& r : set.roads) {
        EXPECT_GE(r.geometry.size(), 2u);
        with_lanes += r.lanes.has_value();
    }
    EXPECT_GT(with_lanes, 300u);
}

TEST(OsmRead, MalformedTagsThrowWhenStrictAndAreCollectedWhenLenient) {
    const TempDir tmp;
    const std::string path = tmp.write("bad.osm", small_network_xml("<tag k='oneway' v='sometimes'/>"));
    const std::string path2 = tmp.write("bad2.osm", []() {
        std::string s = small_network_xml();
        return s.replace(s.find("v='4'"), 5, "v='abc'");
    }());
    try {
        host::osm::read_roads(path2);
        FAIL() << "strict mode accepted lanes=abc";
    } catch (const host::osm::Error& e) {
        EXPECT_EQ(std::string(e.what()), path2 + ": way 10: lanes=abc: not a lane count (an integer 1..20)");
    }
    EXPECT_THROW(host::osm::read_roads(path), host::osm::Error);
    const auto set = host::osm::read_roads(path2, {.lenient = true});
    ASSERT_EQ(set.problems.size(), 1u);
    EXPECT_EQ(set.problems[0].way_id, 10);
    EXPECT_EQ(set.problems[0].key, "lanes");
    EXPECT_EQ(set.problems[0].value, "abc");
    EXPECT_FALSE(set.roads[0].lanes.has_value());
    EXPECT_EQ(set.roads[0].lanes_forward, 2);

    // A way node missing from the file (an extract cut through the way): an error, or skipped when lenient.
    const std::string cut = tmp.write("cut.osm", []() {
        std::string s = small_network_xml();
        return s.replace(s.find("<nd ref='4'/>"), 13, "<nd ref='4'/><nd ref='999'/>");
    }());
    try {
        host::osm::read_roads(cut);
        ADD_FAILURE() << "strict mode accepted a missing node";
    } catch (const host::osm::Error& e) {
        EXPECT_EQ(std::string(e.what()), cut + ": way 10: node=999: node has no location in the file");
    }
    const auto lenient = host::osm::read_roads(cut, {.lenient = true});
    ASSERT_EQ(lenient.problems.size(), 1u);
    EXPECT_EQ(lenient.problems[0].key, "node");
    EXPECT_EQ(lenient.roads[0].node_ids, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
}

TEST(OsmTags, ValueForms) {
    auto parse = [](std::vector<host::osm::Tag> tags, std::size_t expected_problems = 0) {
        Road r;
        std::vector<host::osm::Problem> problems;
        host::osm::parse_road_tags(tags, r, problems);
        EXPECT_EQ(problems.size(), expected_problems);
        return r;
    };
    for (const char* v : {"yes", "true", "1", " yes "}) EXPECT_EQ(parse({{"oneway", v}}).oneway, Oneway::kForward) << v;
    for (const char* v : {"-1", "reverse"}) EXPECT_EQ(parse({{"oneway", v}}).oneway, Oneway::kBackward) << v;
    for (const char* v : {"no", "false", "0"}) EXPECT_EQ(parse({{"oneway", v}}).oneway, Oneway::kNo) << v;
    EXPECT_EQ(parse({{"oneway", "reversible"}}).oneway, Oneway::kReversible);
    EXPECT_EQ(parse({{"highway", "motorway"}}).oneway, Oneway::kForward);
    EXPECT_EQ(parse({{"highway", "motorway"}, {"oneway", "no"}}).oneway, Oneway::kNo);
    EXPECT_EQ(parse({{"highway", "primary"}, {"oneway", "maybe"}}, 1).oneway, Oneway::kNo);
    EXPECT_DOUBLE_EQ(*parse({{"width", "3.5"}}).width_m, 3.5);
    EXPECT_DOUBLE_EQ(*parse({{"width", "7m"}}).width_m, 7.0);
    EXPECT_FALSE(parse({{"width", "12'"}}, 1).width_m.has_value());
    EXPECT_FALSE(parse({{"width", "-3"}}, 1).width_m.has_value());
    EXPECT_FALSE(parse({{"lanes", "2;3"}}, 1).lanes.has_value());
    EXPECT_FALSE(parse({{"lanes", "0"}}, 1).lanes.has_value());
    EXPECT_EQ(parse({{"lanes", "3"}}).lanes, 3);
}

TEST(OsmFilter, BboxAndPolygonClipWaysToTheirInsideRuns) {
    if (!fs::exists(kLiechtenstein)) GTEST_SKIP() << "needs ../shared/data/osm/liechtenstein: absent";
    const host::osm::BBox box{47.12, 9.50, 47.16, 9.55};  // around Vaduz
    const auto all = host::osm::read_roads(kLiechtenstein).roads;
    const auto boxed = host::osm::read_roads(kLiechtenstein, {.bbox = box}).roads;
    // Reference: cut every unfiltered road into its runs of >= 2 consecutive inside nodes with a plain loop.
    std::size_t ref_parts = 0;
    double ref_length_m = 0.0;
    for (const Road& r : all) {
        std::vector<host::geo::LatLon> run;
        auto flush = [&] {
            if (run.size() >= 2) {
                ++ref_parts;
                ref_length_m += host::osm::length_m(run);
            }
            run.clear();
        };
        for (const auto& p : r.geometry) {
            if (box.contains(p)) {
                run.push_back(p);
            } else {
                flush();
            }
        }
        flush();
    }
    std::cout << "Vaduz box: " << boxed.size() << " road parts, " << total_length_m(boxed) << " m\n";
    EXPECT_GT(boxed.size(), 50u);
    EXPECT_LT(boxed.size(), all.size());
    EXPECT_EQ(boxed.size(), ref_parts);
    EXPECT_NEAR(total_length_m(boxed), ref_length_m, 1e-6);
    for (const Road& r : boxed) {
        for (const auto& p : r.geometry) ASSERT_TRUE(box.contains(p));
    }
    // The same area as a polygon gives the same roads.
    const host::osm::Polygon poly{{{47.12, 9.50}, {47.12, 9.55}, {47.16, 9.55}, {47.16, 9.50}}};
    const auto poly_roads = host::osm::read_roads(kLiechtenstein, {.polygon = poly}).roads;
    EXPECT_EQ(poly_roads.size(), boxed.size());
    EXPECT_NEAR(total_length_m(poly_roads), total_length_m(boxed), 1e-6);
    // A box with no roads is an error, not an empty result.
    EXPECT_THROW(host::osm::read_roads(kLiechtenstein, {.bbox = host::osm::BBox{0.0, 0.0, 0.1, 0.1}}),
                 host::osm::Error);
}

TEST(OsmFilter, PolygonContains) {
    const host::osm::Polygon tri{{{0.0, 0.0}, {0.0, 1.0}, {1.0, 0.0}}};
    EXPECT_TRUE(tri.contains({0.2, 0.2}));
    EXPECT_FALSE(tri.contains({0.6, 0.6}));
    EXPECT_FALSE(tri.contains({-0.1, 0.5}));
    const host::osm::Polygon empty;
    EXPECT_FALSE(empty.contains({0.0, 0.0}));
}

// What is not mapped is counted by reason; bridges, tunnels, layers and turn lanes are read.
TEST(OsmRead, SkippedWaysAreCountedAndStructureTagsRead) {
    const TempDir tmp;
    std::string xml = small_network_xml(
        "<tag k='turn:lanes' v='left|through|through;right'/><tag k='bridge' v='yes'/>"
        "<tag k='layer' v='1'/>");
    xml.replace(xml.find("<tag k='oneway' v='-1'/>"), 24,
                "<tag k='oneway' v='-1'/><tag k='tunnel' v='building_passage'/>");
    const std::string path = tmp.write("net.osm", xml);
    const auto all = host::osm::read_roads(path);
    ASSERT_EQ(all.roads.size(), 4u);
    EXPECT_EQ(all.roads[0].turn_lanes, "left|through|through;right");
    EXPECT_TRUE(all.roads[0].bridge);
    EXPECT_EQ(all.roads[0].layer, 1);
    EXPECT_TRUE(all.roads[1].tunnel);
    EXPECT_FALSE(all.roads[2].tunnel);
    EXPECT_EQ(all.skipped, (std::map<std::string, size_t>{{"highway=footway", 1}}));
    const auto seen = host::osm::read_roads(path, {.skip_tunnels = true});
    ASSERT_EQ(seen.roads.size(), 3u);
    EXPECT_EQ(seen.skipped, (std::map<std::string, size_t>{{"highway=footway", 1}, {"tunnel", 1}}));
    const auto boxed = host::osm::read_roads(path, {.bbox = host::osm::BBox{46.9, 9.0, 47.0005, 9.5006}});
    EXPECT_EQ(boxed.skipped.at("outside the area filter"), 1u);  // the loop lies north-east of the box

    std::string bad = small_network_xml("<tag k='layer' v='high'/>");
    const std::string bad_path = tmp.write("bad-layer.osm", bad);
    EXPECT_THROW(host::osm::read_roads(bad_path), host::osm::Error);
}
