// The model (type table, duplicate merging, reprojection) and the two small parsers (protobuf text, XML).
#include <gtest/gtest.h>

#include "host/hdmap/map.h"
#include "host/hdmap/pbtxt.h"
#include "host/hdmap/xml.h"

namespace hm = host::hdmap;
using BT = hm::BoundaryType;

TEST(TypeTable, MapsTypesOntoThePapersThreeClasses) {
    EXPECT_EQ(hm::lane_class(BT::kWhiteBroken), hm::LaneClass::kWhiteBroken);
    EXPECT_EQ(hm::lane_class(BT::kWhiteSolid), hm::LaneClass::kWhiteSolid);
    EXPECT_EQ(hm::lane_class(BT::kYellowSolid), hm::LaneClass::kYellow);
    EXPECT_EQ(hm::lane_class(BT::kYellowBroken), hm::LaneClass::kYellow);
    EXPECT_EQ(hm::lane_class(BT::kDoubleYellow), hm::LaneClass::kYellow);
    EXPECT_FALSE(hm::lane_class(BT::kNone));
    EXPECT_FALSE(hm::lane_class(BT::kCurb));
    EXPECT_FALSE(hm::lane_class(BT::kUnknown));
    EXPECT_EQ(static_cast<int>(hm::LaneClass::kYellow), 2);
}

TEST(TypeTable, NamesRoundTrip) {
    for (BT t : {BT::kWhiteBroken, BT::kWhiteSolid, BT::kYellowSolid, BT::kYellowBroken, BT::kDoubleYellow, BT::kNone,
                 BT::kCurb, BT::kUnknown}) {
        EXPECT_EQ(hm::boundary_type_from_string(hm::to_string(t)), t);
    }
    EXPECT_FALSE(hm::boundary_type_from_string("purple"));
    EXPECT_EQ(hm::color_name(BT::kDoubleYellow), "yellow");
    EXPECT_EQ(hm::color_name(BT::kWhiteBroken), "white");
    EXPECT_EQ(hm::color_name(BT::kCurb), "");
}

namespace {
hm::Boundary line(const std::string& id, BT type, std::vector<Eigen::Vector2d> pts) {
    hm::Boundary b;
    b.source_id = id;
    b.type = type;
    b.points_local = std::move(pts);
    return b;
}
}  // namespace

TEST(MergeDuplicates, SharedBoundariesBecomeOneAndLanesAreRemapped) {
    hm::Map map;
    const std::vector<Eigen::Vector2d> p{{0, 0}, {10, 0}, {20, 1}};
    const std::vector<Eigen::Vector2d> rev(p.rbegin(), p.rend());
    map.boundaries.push_back(line("a", BT::kWhiteBroken, p));
    map.boundaries.push_back(line("b", BT::kWhiteSolid, {{0, 3}, {20, 4}}));
    map.boundaries.push_back(line("c", BT::kWhiteBroken, rev));  // the same line drawn backwards
    map.boundaries.push_back(line("d", BT::kWhiteSolid, p));     // same points, other type: kept
    std::vector<Eigen::Vector2d> near = p;
    near[1].x() += 5e-4;
    map.boundaries.push_back(line("e", BT::kWhiteBroken, near));  // within 1 mm
    hm::Lane lane;
    lane.left = {2};
    lane.right = {4};
    map.lanes.push_back(lane);
    hm::merge_duplicate_boundaries(map);
    ASSERT_EQ(map.boundaries.size(), 3u);
    EXPECT_EQ(map.boundaries[0].source_id, "a|c|e");
    EXPECT_EQ(map.lanes[0].left, std::vector<int>{0});
    EXPECT_EQ(map.lanes[0].right, std::vector<int>{0});
    EXPECT_EQ(map.boundaries[2].source_id, "d");
}

TEST(Reproject, MovesTheFrameAndKeepsWgs84Positions) {
    hm::Map map;
    map.crs = host::geo::LocalFrame({49.0, 8.4}).crs();
    map.boundaries.push_back(line("a", BT::kWhiteSolid, {{1000, -2000}, {1500, 300}}));
    const auto before = map.frame().to_wgs84(map.boundaries[0].points_local[1]);
    hm::reproject(map, {49.01, 8.43});
    EXPECT_DOUBLE_EQ(map.crs.origin.lat_deg, 49.01);
    const auto after = map.frame().to_wgs84(map.boundaries[0].points_local[1]);
    EXPECT_LT(host::geo::geodesic_distance_m(before, after), 1e-6);
}

TEST(Pbtxt, ParsesNestedMessagesScalarsListsAndComments) {
    const std::string text = R"(# a comment
header { version: "1.5" projection { proj: "+proj=utm +zone=10" } }
lane {
  id { id: "lane_3" }
  length: 48.76   # trailing comment
  type: CITY_DRIVING
  tags: [1, 2.5, -3e2]
  name: "a\"b" 'c'
  old < x: 1 >,
}
lane { id: { id: "lane_4" } }
)";
    const auto root = hm::pbtxt::parse(text, "mem.txt");
    ASSERT_EQ(root.all("lane").size(), 2u);
    const auto& lane = *root.all("lane")[0];
    EXPECT_EQ(lane.child("id")->text("id"), "lane_3");
    EXPECT_DOUBLE_EQ(lane.number("length", 0.0, "mem.txt"), 48.76);
    EXPECT_EQ(lane.text("type"), "CITY_DRIVING");
    ASSERT_EQ(lane.all("tags").size(), 3u);
    EXPECT_EQ(lane.all("tags")[2]->value, "-3e2");
    EXPECT_EQ(lane.text("name"), "a\"bc");
    EXPECT_DOUBLE_EQ(lane.child("old")->number("x", 0.0, "mem.txt"), 1.0);
    EXPECT_EQ(root.all("lane")[1]->child("id")->text("id"), "lane_4");
    EXPECT_EQ(root.child("header")->child("projection")->text("proj"), "+proj=utm +zone=10");
    EXPECT_EQ(lane.line, 3);
}

TEST(Pbtxt, ErrorsNameTheFileAndLine) {
    try {
        hm::pbtxt::parse("lane {\n  id {\n    id: \"x\"\n", "base_map.txt");
        FAIL() << "no error";
    } catch (const hm::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("base_map.txt:"), std::string::npos) << msg;
        EXPECT_NE(msg.find("not closed"), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    EXPECT_THROW(hm::pbtxt::parse("a: \"unterminated\n", "f"), hm::Error);
    EXPECT_THROW(hm::pbtxt::parse("a b", "f"), hm::Error);
    EXPECT_THROW(hm::pbtxt::parse("a: }", "f"), hm::Error);
    EXPECT_THROW(hm::pbtxt::parse(std::string(200, '{'), "f"), hm::Error);
    const auto n = hm::pbtxt::parse("x: abc", "f");
    EXPECT_THROW(n.number("x", 0.0, "f"), hm::Error);
}

TEST(Xml, ParsesElementsAttributesTextAndComments) {
    const auto doc = hm::xml::parse(
        "<?xml version='1.0'?>\n<!-- origin lat=1 -->\n<a k='v &amp; w'>\n <b "
        "x=\"1\"/><c><![CDATA[+proj=tmerc]]></c></a>",
        "mem.xml");
    EXPECT_EQ(doc.root.name, "a");
    EXPECT_EQ(*doc.root.attribute("k"), "v & w");
    ASSERT_EQ(doc.root.children.size(), 2u);
    EXPECT_EQ(doc.root.child("b")->line, 4);
    EXPECT_EQ(doc.root.child("c")->text, "+proj=tmerc");
    ASSERT_EQ(doc.comments.size(), 1u);
    EXPECT_EQ(hm::xml::escape("a<'&\">"), "a&lt;&apos;&amp;&quot;&gt;");
}

TEST(Xml, TruncatedAndMalformedDocumentsThrowWithLine) {
    try {
        hm::xml::parse("<osm>\n<node id='1'>\n", "map.osm");
        FAIL() << "no error";
    } catch (const hm::Error& e) { EXPECT_EQ(std::string(e.what()).rfind("map.osm:", 0), 0u) << e.what(); }
    EXPECT_THROW(hm::xml::parse("<a><b></a>", "x"), hm::Error);
    EXPECT_THROW(hm::xml::parse("", "x"), hm::Error);
}
