// DBSCAN against scikit-learn on real lane points: the ground-truth lane images of the real Karlsruhe
// Lanelet2 map (1 px lines, as `sio-mapper run --oracle` draws them) on overlapping, rotated 64 m tiles, turned
// into points by the mapper's own append_lane_points. Skipped when the map, python3 with sklearn, or the
// baseline script is absent.
#include <gtest/gtest.h>

#include <cmath>

#include "host/hdmap/io.h"
#include "host/hdmap/rasterize.h"
#include "host/mapper/dbscan.h"
#include "host/mapper/lane_points.h"
#include "test_points.h"

namespace {

const std::string kBaselines = std::string(SIO_SHARED_DIR) + "/tools/baselines";
const std::string kKarlsruhe = std::string(SIO_SHARED_DIR) + "/data/hdmaps/lanelet2-karlsruhe/mapping_example.osm";

// Tiles every 48 m over the map's extent, headings cycling through 9 angles (so points of overlapping tiles are
// not on one lattice, as with the pipeline's road-aligned tiles).
std::vector<double> karlsruhe_lane_points() {
    const host::hdmap::Map map = host::hdmap::read_lanelet2(kKarlsruhe);
    const host::hdmap::SegmentIndex index(map);
    Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& s : index.segments()) {
        lo = lo.cwiseMin(s.a_local).cwiseMin(s.b_local);
        hi = hi.cwiseMax(s.a_local).cwiseMax(s.b_local);
    }
    std::vector<host::mapper::LanePoint> pts;
    int k = 0;
    for (double y = lo.y(); y <= hi.y() + 48.0; y += 48.0)
        for (double x = lo.x(); x <= hi.x() + 48.0; x += 48.0, ++k) {
            host::mapper::LaneImage im;
            im.geometry.centre_local = {x, y};
            im.geometry.heading_rad = 0.35 * (k % 9);
            im.width = im.geometry.width_px;
            im.height = im.geometry.height_px;
            const cv::Mat label = host::hdmap::rasterize_lanes(index, im.geometry);
            const size_t plane = static_cast<size_t>(im.width) * static_cast<size_t>(im.height);
            im.prob.assign(3 * plane, 0.0f);
            for (int r = 0; r < label.rows; ++r)
                for (int c = 0; c < label.cols; ++c)
                    for (int ch = 0; ch < 3; ++ch)
                        if (label.at<cv::Vec3b>(r, c)[ch])
                            im.prob[static_cast<size_t>(ch) * plane + static_cast<size_t>(r * label.cols + c)] = 1.0f;
            host::mapper::append_lane_points(im, k, 0.5f, pts);
        }
    std::vector<double> xy;
    xy.reserve(2 * pts.size());
    for (const auto& p : pts) xy.insert(xy.end(), {p.p_local.x(), p.p_local.y()});
    return xy;
}

}  // namespace

TEST(DbscanSklearnReal, KarlsruheOracleLanePointsAtTheMappersSettings) {
    if (!mapper_test::file_exists(kKarlsruhe)) GTEST_SKIP() << "needs ../shared/data/hdmaps/lanelet2-karlsruhe: absent";
    if (!mapper_test::file_exists(kBaselines + "/sklearn_dbscan.py"))
        GTEST_SKIP() << "needs ../shared/tools/baselines/sklearn_dbscan.py: absent";
    if (!mapper_test::python_has("sklearn") || !mapper_test::python_has("numpy"))
        GTEST_SKIP() << "needs /usr/bin/python3 with numpy and sklearn: absent";
    const std::vector<double> xy = karlsruhe_lane_points();
    const size_t n = xy.size() / 2;
    ASSERT_GT(n, 20000u) << "Karlsruhe has ~4 km of lane lines";
    mapper_test::TempDir dir("sio-dbscan-real");
    const std::string points = (dir.path() / "karlsruhe.f64").string(), labels = (dir.path() / "labels.i32").string();
    {
        std::ofstream f(points, std::ios::binary);
        f.write(reinterpret_cast<const char*>(xy.data()), static_cast<std::streamsize>(xy.size() * sizeof(double)));
    }
    // The clustering mapper's (1.5 m, 6), the graph mapper's (1.25 m, 4) and the branch re-clustering's (0.5 m, 6).
    for (const auto& [eps, min_pts] : {std::pair{1.5, 6}, std::pair{1.25, 4}, std::pair{0.5, 6}}) {
        const std::string ref = "/usr/bin/python3 " + kBaselines + "/sklearn_dbscan.py " + points + " " +
                                std::to_string(eps) + " " + std::to_string(min_pts) + " 1 " + labels;
        std::string json;
        ASSERT_EQ(mapper_test::run_command(ref, &json), 0) << ref;
        const std::vector<int32_t> sk_labels = mapper_test::read_binary<int32_t>(labels, n);
        const std::vector<uint8_t> sk_core = mapper_test::read_binary<uint8_t>(labels, n, n * sizeof(int32_t));
        ASSERT_EQ(sk_labels.size(), n);
        const host::mapper::DbscanResult r = host::mapper::dbscan(xy.data(), n, eps, min_pts, 2);
        EXPECT_EQ(r.is_core, sk_core) << "eps " << eps;
        EXPECT_EQ(r.n_clusters, *std::max_element(sk_labels.begin(), sk_labels.end()) + 1) << "eps " << eps;
        size_t differ = 0;
        for (size_t i = 0; i < n; ++i) differ += r.labels[i] != sk_labels[i];
        EXPECT_EQ(differ, 0u) << "of " << n << " labels at eps " << eps << "; sklearn: " << json;
        EXPECT_GT(r.n_clusters, 10) << "eps " << eps;
    }
}
