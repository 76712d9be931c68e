// OpenDRIVE geometry against closed forms and numeric integrals; the reader on hand-written and real files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "host/hdmap/io.h"
#include "host/hdmap/opendrive_geometry.h"
#include "host/hdmap/xml.h"
#include "test_util.h"

namespace hm = host::hdmap;
namespace odr = host::hdmap::odr;
using G = odr::Geometry;

namespace {

// Composite Simpson of (cos, sin)(heading(s)) over [0, L]: the "high-resolution numeric integral".
template <class H>
Eigen::Vector2d simpson_position(H heading, double L, int n = 200000) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    const double h = L / n;
    for (int i = 0; i <= n; ++i) {
        const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        const double th = heading(i * h);
        sum += w * Eigen::Vector2d(std::cos(th), std::sin(th));
    }
    return sum * (h / 3.0);
}

// Fresnel integrals C(z) = int_0^z cos(pi t^2 / 2) dt and S(z) by their power series (|z| < 3).
void fresnel(double z, double& C, double& S) {
    C = S = 0.0;
    const double a = M_PI / 2.0;
    double fact = 1.0;  // n!
    for (int n = 0; n < 60; ++n) {
        if (n > 0) fact *= n;
        const double term = std::pow(a, n) * std::pow(z, 2 * n + 1) / (fact * (2 * n + 1));
        const int k = n / 2;
        const double sign = (k % 2 == 0) ? 1.0 : -1.0;
        if (n % 2 == 0)
            C += sign * term;
        else
            S += sign * term;
    }
}

G make(G::Kind kind, Eigen::Vector2d p, double hdg, double length) {
    G g;
    g.kind = kind;
    g.start = {p, hdg};
    g.length_m = length;
    return g;
}

}  // namespace

TEST(OdrGeometry, LineIsExact) {
    const G g = make(G::Kind::kLine, {10, -5}, 0.7, 40.0);
    const odr::Pose p = g.at(25.0);
    EXPECT_NEAR(p.p.x(), 10 + 25 * std::cos(0.7), 1e-12);
    EXPECT_NEAR(p.p.y(), -5 + 25 * std::sin(0.7), 1e-12);
    EXPECT_DOUBLE_EQ(p.hdg_rad, 0.7);
}

TEST(OdrGeometry, ArcEndPointMatchesTheCircle) {
    for (double k : {0.05, -0.2, 1e-9, 2e-3}) {
        G g = make(G::Kind::kArc, {3, 4}, -1.1, 30.0);
        g.curvature = k;
        const Eigen::Vector2d centre = g.start.p + Eigen::Vector2d(-std::sin(-1.1), std::cos(-1.1)) / k;
        const double h1 = -1.1 + k * 30.0;
        const Eigen::Vector2d end = centre + Eigen::Vector2d(std::sin(h1), -std::cos(h1)) / k;
        const odr::Pose p = g.at(30.0);
        // 1/k = 1e9 m for the near-line case: the closed form itself loses ~1e-7 m there.
        EXPECT_NEAR((p.p - end).norm(), 0.0, std::abs(k) < 1e-6 ? 1e-5 : 1e-10) << "k=" << k;
        EXPECT_NEAR(p.hdg_rad, h1, 1e-12);
    }
}

TEST(OdrGeometry, ClothoidMatchesFresnelClosedForm) {
    // From curvature 0 with rate c: x = sqrt(pi/c) C(L sqrt(c/pi)), y = sqrt(pi/c) S(L sqrt(c/pi)).
    const double c = 0.002, L = 50.0;
    G g = make(G::Kind::kSpiral, {0, 0}, 0.0, L);
    g.curv_start = 0.0;
    g.curv_end = c * L;
    double C = 0, S = 0;
    fresnel(L * std::sqrt(c / M_PI), C, S);
    const odr::Pose p = g.at(L);
    EXPECT_NEAR(p.p.x(), std::sqrt(M_PI / c) * C, 1e-9);
    EXPECT_NEAR(p.p.y(), std::sqrt(M_PI / c) * S, 1e-9);
    EXPECT_NEAR(p.hdg_rad, 0.5 * c * L * L, 1e-12);
}

TEST(OdrGeometry, ClothoidMatchesHighResolutionIntegral) {
    struct Case {
        double k0, k1, L, hdg;
    };
    for (const Case& cs : {Case{-0.02, 0.05, 80.0, 0.3}, Case{0.1, -0.1, 60.0, -2.0}, Case{0.0, 0.3, 40.0, 1.0}}) {
        G g = make(G::Kind::kSpiral, {100, 200}, cs.hdg, cs.L);
        g.curv_start = cs.k0;
        g.curv_end = cs.k1;
        const double rate = (cs.k1 - cs.k0) / cs.L;
        for (double s : {cs.L * 0.37, cs.L}) {
            const Eigen::Vector2d ref =
                Eigen::Vector2d(100, 200) +
                simpson_position([&](double t) { return cs.hdg + cs.k0 * t + 0.5 * rate * t * t; }, s);
            EXPECT_NEAR((g.at(s).p - ref).norm(), 0.0, 1e-9) << "k0=" << cs.k0 << " s=" << s;
        }
    }
}

TEST(OdrGeometry, ConstantCurvatureSpiralIsTheArc) {
    G s = make(G::Kind::kSpiral, {1, 2}, 0.4, 25.0);
    s.curv_start = s.curv_end = 0.08;
    G a = make(G::Kind::kArc, {1, 2}, 0.4, 25.0);
    a.curvature = 0.08;
    EXPECT_NEAR((s.at(25.0).p - a.at(25.0).p).norm(), 0.0, 1e-11);
}

TEST(OdrGeometry, Poly3IsParametrizedByArcLength) {
    G g = make(G::Kind::kPoly3, {5, 5}, 0.5, 30.0);
    g.a = 0.3, g.b = 0.1, g.c = 0.01, g.d = -2e-4;
    for (double ds : {7.0, 30.0}) {
        const odr::Pose p = g.at(ds);
        // Back to the local (u, v) frame: v must be the polynomial of u, and the arc length to u must be ds.
        const Eigen::Vector2d d = p.p - g.start.p;
        const double u = d.x() * std::cos(0.5) + d.y() * std::sin(0.5);
        const double v = -d.x() * std::sin(0.5) + d.y() * std::cos(0.5);
        EXPECT_NEAR(v, g.a + u * (g.b + u * (g.c + u * g.d)), 1e-9);
        const int n = 20000;
        double len = 0.0;
        for (int i = 0; i <= n; ++i) {
            const double t = u * i / n;
            const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
            const double dv = g.b + t * (2 * g.c + 3 * g.d * t);
            len += w * std::sqrt(1 + dv * dv);
        }
        EXPECT_NEAR(len * u / n / 3.0, ds, 1e-8);
    }
}

TEST(OdrGeometry, ParamPoly3NormalizedAndArcLengthAgree) {
    const double L = 20.0;
    G arcl = make(G::Kind::kParamPoly3, {0, 0}, 0.2, L);
    arcl.bU = 1.0, arcl.cU = -0.001, arcl.aV = 0.1, arcl.cV = 0.004, arcl.dV = -1e-4;
    G norm = arcl;
    norm.normalized_p = true;  // u(p L) with p in [0, 1]
    norm.bU = arcl.bU * L, norm.cU = arcl.cU * L * L, norm.dU = arcl.dU * L * L * L;
    norm.aV = arcl.aV, norm.bV = arcl.bV * L, norm.cV = arcl.cV * L * L, norm.dV = arcl.dV * L * L * L;
    for (double ds : {0.0, 6.5, 20.0}) {
        EXPECT_NEAR((arcl.at(ds).p - norm.at(ds).p).norm(), 0.0, 1e-12);
        EXPECT_NEAR(arcl.at(ds).hdg_rad, norm.at(ds).hdg_rad, 1e-12);
    }
    G line = make(G::Kind::kParamPoly3, {2, 3}, 1.0, 10.0);
    line.bU = 1.0;
    EXPECT_NEAR((line.at(4.0).p - Eigen::Vector2d(2 + 4 * std::cos(1.0), 3 + 4 * std::sin(1.0))).norm(), 0, 1e-12);
}

TEST(OdrGeometry, PiecewiseCubicsUseTheRecordInEffect) {
    const std::vector<odr::Cubic> w{{0.0, 3.0, 0, 0, 0}, {10.0, 3.0, 0.1, 0, 0}, {20.0, 4.0, 0, 0, -1e-3}};
    EXPECT_DOUBLE_EQ(odr::eval_piecewise(w, 5.0), 3.0);
    EXPECT_DOUBLE_EQ(odr::eval_piecewise(w, 15.0), 3.5);
    EXPECT_DOUBLE_EQ(odr::eval_piecewise(w, 30.0), 4.0 - 1.0);
    EXPECT_DOUBLE_EQ(odr::eval_piecewise({}, 3.0), 0.0);
}

namespace {
const char* kStraightXodr = R"(<?xml version="1.0"?>
<OpenDRIVE><header><geoReference><![CDATA[ +proj=tmerc +lat_0=48 +lon_0=11 +k=1 +x_0=0 +y_0=0 ]]></geoReference></header>
 <road id="A" length="100" junction="-1">
  <link><successor elementType="road" elementId="B" contactPoint="start"/></link>
  <planView><geometry s="0" x="0" y="0" hdg="0" length="100"><line/></geometry></planView>
  <lanes>
   <laneOffset s="0" a="0.5" b="0" c="0" d="0"/>
   <laneSection s="0">
    <left><lane id="1" type="driving"><width sOffset="0" a="3.0" b="0" c="0" d="0"/>
      <roadMark sOffset="0" type="none"/></lane></left>
    <center><lane id="0" type="none"><roadMark sOffset="0" type="solid" color="yellow"/></lane></center>
    <right>
     <lane id="-1" type="driving"><link><successor id="-1"/></link>
      <width sOffset="0" a="3.5" b="0.01" c="0" d="0"/>
      <roadMark sOffset="0" type="broken" color="standard"/><roadMark sOffset="50" type="solid" color="white"/></lane>
     <lane id="-2" type="sidewalk"><width sOffset="0" a="3" b="0" c="0" d="0"/><roadMark sOffset="0" type="curb"/></lane>
    </right>
   </laneSection>
  </lanes>
 </road>
 <road id="B" length="31.41592653589793" junction="7">
  <link><predecessor elementType="road" elementId="A" contactPoint="end"/></link>
  <planView><geometry s="0" x="100" y="0" hdg="0" length="31.41592653589793"><arc curvature="0.05"/></geometry></planView>
  <lanes><laneSection s="0">
    <center><lane id="0" type="none"/></center>
    <right><lane id="-1" type="driving"><link><predecessor id="-1"/></link><width sOffset="0" a="2" b="0" c="0" d="0"/>
      <roadMark sOffset="0" type="solid solid" color="yellow"/></lane></right>
  </laneSection></lanes>
 </road>
</OpenDRIVE>)";
}  // namespace

TEST(OpenDriveReader, HandWrittenRoadsGiveTheExpectedBordersTypesAndLinks) {
    const std::string path = hdmap_test::temp_path("hand.xodr");
    std::ofstream(path) << kStraightXodr;
    hm::OpenDriveOptions opt;
    opt.read.origin = host::geo::LatLon{48.0, 11.0};  // the local frame is then the file's tmerc frame
    const hm::Map map = hm::read_opendrive(path, opt);
    std::filesystem::remove(path);
    ASSERT_EQ(map.lanes.size(), 4u);
    ASSERT_EQ(map.boundaries.size(), 7u);  // A: centre, 1, -1 (2 marks), -2; B: centre, -1
    auto find = [&](const std::string& id) -> const hm::Boundary& {
        for (const auto& b : map.boundaries)
            if (b.source_id == id) return b;
        throw std::runtime_error("no boundary " + id);
    };
    const auto& centre = find("road A section 0 lane 0");
    EXPECT_EQ(centre.type, hm::BoundaryType::kYellowSolid);
    for (const auto& p : centre.points_local) EXPECT_NEAR(p.y(), 0.5, 1e-6);
    EXPECT_NEAR(centre.length_m(), 100.0, 1e-4);
    const auto& broken = find("road A section 0 lane -1 mark 0");
    const auto& solid = find("road A section 0 lane -1 mark 1");
    EXPECT_EQ(broken.type, hm::BoundaryType::kWhiteBroken);
    EXPECT_EQ(solid.type, hm::BoundaryType::kWhiteSolid);
    EXPECT_NEAR(broken.points_local.back().x(), 50.0, 1e-6);
    EXPECT_NEAR(solid.points_local.front().x(), 50.0, 1e-6);
    for (const auto* b : {&broken, &solid})
        for (const auto& p : b->points_local) EXPECT_NEAR(p.y(), 0.5 - (3.5 + 0.01 * p.x()), 1e-6);
    for (const auto& p : find("road A section 0 lane -2").points_local) EXPECT_NEAR(p.y(), -6.0 - 0.01 * p.x(), 1e-6);
    EXPECT_EQ(find("road A section 0 lane -2").type, hm::BoundaryType::kCurb);
    for (const auto& p : find("road A section 0 lane 1").points_local) EXPECT_NEAR(p.y(), 3.5, 1e-6);
    // Road B: a left-turning half... quarter-ish arc of radius 20 centred at (100, 20); its right lane's outer
    // border has radius 22.
    const auto& outer = find("road B section 0 lane -1");
    EXPECT_EQ(outer.type, hm::BoundaryType::kDoubleYellow);
    for (const auto& p : outer.points_local) EXPECT_NEAR((p - Eigen::Vector2d(100, 20)).norm(), 22.0, 1e-6);
    // Lanes: right lanes follow +s; the left lane's centre line runs from x = 100 back to 0.
    const hm::Lane* a1 = nullptr;
    const hm::Lane* b1 = nullptr;
    for (const auto& l : map.lanes) {
        if (l.source_id == "road A section 0 lane -1") a1 = &l;
        if (l.source_id == "road B section 0 lane -1") b1 = &l;
        if (l.source_id == "road A section 0 lane 1") { EXPECT_NEAR(l.centerline_local.front().x(), 100.0, 1e-6); }
    }
    ASSERT_TRUE(a1 && b1);
    EXPECT_EQ(a1->left.size(), 1u);
    EXPECT_EQ(a1->right.size(), 2u);
    EXPECT_EQ(map.boundaries[static_cast<std::size_t>(a1->left[0])].source_id, "road A section 0 lane 0");
    ASSERT_EQ(a1->successors.size(), 1u);
    EXPECT_EQ(&map.lanes[static_cast<std::size_t>(a1->successors[0])], b1);
    EXPECT_TRUE(b1->is_intersection);
    EXPECT_EQ(a1->kind, "driving");
}

// Found by tests/fuzz (fuzz_opendrive): a width polynomial that overflows to inf made NaN coordinates, whose
// geo::Error ("invalid WGS84 coordinate (lat -nan, lon -nan)") escaped read_opendrive without the file's name.
TEST(OpenDriveReader, OverflowingWidthIsTheFilesError) {
    std::string xodr = kStraightXodr;
    const std::string width_b = R"(<width sOffset="0" a="2" b="0")";
    ASSERT_NE(xodr.find(width_b), std::string::npos);
    xodr.replace(xodr.find(width_b), width_b.size(), R"(<width sOffset="0" a="2" b="1e308")");
    const std::string path = hdmap_test::temp_path("overflow.xodr");
    std::ofstream(path) << xodr;
    try {
        (void)hm::read_opendrive(path, {});
        ADD_FAILURE() << "no Error";
    } catch (const hm::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
    }
    std::filesystem::remove(path);
}

TEST(OpenDriveReader, MunichGeometriesAreContinuous) {
    // A real file check of the line/arc evaluation: each geometry ends where the file says the next begins.
    const std::string path = hdmap_test::hdmaps_dir() + "/opendrive-munich-mona/MONAEast.xodr";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data/hdmaps/opendrive-munich-mona: absent";
    const auto doc = hm::xml::parse(hm::read_text_file(path), path);
    int checked = 0;
    double worst_m = 0.0;
    for (const auto& road : doc.root.children) {
        if (road.name != "road") continue;
        std::vector<G> geoms;
        for (const auto& g : road.child("planView")->children) {
            if (g.name != "geometry") continue;
            G x = make(g.children.at(0).name == "arc" ? G::Kind::kArc : G::Kind::kLine,
                       {std::stod(*g.attribute("x")), std::stod(*g.attribute("y"))}, std::stod(*g.attribute("hdg")),
                       std::stod(*g.attribute("length")));
            if (x.kind == G::Kind::kArc) x.curvature = std::stod(*g.children.at(0).attribute("curvature"));
            geoms.push_back(x);
        }
        for (std::size_t i = 0; i + 1 < geoms.size(); ++i) {
            worst_m = std::max(worst_m, (geoms[i].at(geoms[i].length_m).p - geoms[i + 1].start.p).norm());
            ++checked;
        }
    }
    EXPECT_EQ(checked, 83);
    EXPECT_LT(worst_m, 1e-3);
    std::printf("Munich: %d joints, worst gap %.2e m\n", checked, worst_m);
}
