// The dataset writer: files and format, masks, labels, coefficients, whole maps held out for validation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/world/dataset.h"
#include "host/world/town.h"

namespace {

using namespace host::world;

DatasetSource town_source(std::uint64_t seed, bool val) {
    TownConfig tc;
    tc.seed = seed;
    tc.target_road_length_m = 600;
    Town t = generate_town(tc);
    DatasetSource s;
    s.name = "town-" + std::to_string(seed);
    s.map = std::move(t.map);
    s.extra_surface = std::move(t.extra_surface);
    s.roads = std::move(t.roads);
    s.junctions = std::move(t.junctions);
    s.validation = val;
    return s;
}

// A training town and a held-out one.
std::vector<DatasetSource> train_and_val_towns() {
    std::vector<DatasetSource> sources;
    sources.push_back(town_source(1, false));
    sources.push_back(town_source(2, true));
    return sources;
}

TEST(Dataset, WritesSamplesInTheTrainerFormatWithHeldOutMaps) {
    const std::string dir = (std::filesystem::temp_directory_path() / "sio_world_dataset_test").string();
    std::filesystem::remove_all(dir);
    const std::vector<DatasetSource> sources = train_and_val_towns();
    DatasetConfig cfg;
    cfg.tiles = 12;
    cfg.val_share = 0.25;
    const DatasetReport rep = write_dataset(sources, cfg, dir);
    EXPECT_EQ(rep.train, 9);
    EXPECT_EQ(rep.val, 3);
    EXPECT_EQ(rep.per_source.at("town-2"), 3) << "validation samples come only from the held-out map";
    EXPECT_EQ(rep.per_source.at("town-1"), 9);
    int labelled = 0;
    for (const std::string split : {"train", "val"})
        for (int k = 0; k < (split == "train" ? 9 : 3); ++k) {
            char id[16];
            std::snprintf(id, sizeof id, "%06d", k);
            const std::string stem = dir + "/" + split + "/" + id;
            const cv::Mat rgb = cv::imread(stem + ".rgb.png", cv::IMREAD_UNCHANGED);
            const cv::Mat lanes = cv::imread(stem + ".lanes.png", cv::IMREAD_UNCHANGED);
            ASSERT_EQ(rgb.type(), CV_8UC3) << stem;
            ASSERT_EQ(lanes.type(), CV_8UC3);
            ASSERT_EQ(rgb.rows, 256);
            // Masked: a good part of the tile is black (off the road mask), the road is not.
            cv::Mat grey;
            cv::cvtColor(rgb, grey, cv::COLOR_BGR2GRAY);
            const int road_px = cv::countNonZero(grey);
            EXPECT_GT(road_px, 2000);
            EXPECT_LT(road_px, 256 * 256);
            // Labels are 0 / 255 only.
            for (auto it = lanes.begin<cv::Vec3b>(); it != lanes.end<cv::Vec3b>(); ++it)
                for (int c = 0; c < 3; ++c) ASSERT_TRUE((*it)[c] == 0 || (*it)[c] == 255);
            labelled += cv::countNonZero(lanes.reshape(1)) > 0;
            std::ifstream f(stem + ".json");
            const nlohmann::json j = nlohmann::json::parse(f);
            ASSERT_EQ(j.at("coeffs").size(), 3u);
            EXPECT_GE(j.at("lanes").get<int>(), 1);
            EXPECT_LE(j.at("lanes").get<int>(), 8);
            EXPECT_EQ(j.at("label_source").get<std::string>(), "exact");  // rendered from the map itself
            // The tile is road-aligned and centred on its road: the fitted road passes near the centre.
            EXPECT_LT(std::abs(j.at("coeffs")[0].get<double>()), 0.2);
        }
    EXPECT_GE(labelled, 10);
    // The renderer's gap closing (on by default) is recorded in the manifest.
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir + "/manifest.json")).at("surface_gap_close_m").get<double>(),
              1.0);
    std::filesystem::remove_all(dir);
    // Every source held out: a validation-only dataset (e.g. the held-out aerial tiles).
    cfg.tiles = 2;
    const DatasetReport only_val = write_dataset({town_source(3, true)}, cfg, dir);
    EXPECT_EQ(only_val.train, 0);
    EXPECT_EQ(only_val.val, 2);
    EXPECT_FALSE(std::filesystem::exists(dir + "/train"));
    std::filesystem::remove_all(dir);
}

double mean_grey(const cv::Mat& grey, const cv::Mat& where) {
    return cv::countNonZero(where) ? cv::mean(grey, where)[0] : 0.0;
}

// Mean grey of the label pixels over that of the road beyond 4 px of any label, over 24 samples of a tile.
double paint_ratio(const std::string& json, const std::string& dir) {
    std::filesystem::remove_all(dir);
    DatasetSource src = source_from_aerial_lanes("sat_1", json);
    EXPECT_EQ(src.image.cols, 2048);  // 4096 px at 0.125 m/px -> 0.25 m/px
    src.validation = true;
    DatasetConfig cfg;
    cfg.tiles = 24;
    cfg.seed = 4;
    EXPECT_EQ(write_dataset({src}, cfg, dir).val, 24);
    double on_label = 0, off_label = 0;
    for (int k = 0; k < 24; ++k) {
        char id[16];
        std::snprintf(id, sizeof id, "%06d", k);
        const cv::Mat rgb = cv::imread(dir + "/val/" + id + ".rgb.png");
        const cv::Mat lanes = cv::imread(dir + "/val/" + id + ".lanes.png");
        cv::Mat grey, lane_any, road, dilated;
        cv::cvtColor(rgb, grey, cv::COLOR_BGR2GRAY);
        cv::cvtColor(lanes, lane_any, cv::COLOR_BGR2GRAY);
        lane_any = lane_any > 0;
        road = grey > 0;
        cv::dilate(lane_any, dilated, cv::Mat(), cv::Point(-1, -1), 4);
        on_label += mean_grey(grey, lane_any & road);
        off_label += mean_grey(grey, road & ~dilated);
    }
    std::filesystem::remove_all(dir);
    return on_label / off_label;
}

TEST(Dataset, AerialLanesSamplesPutTheLabelsOnThePaint) {
    // Real imagery: the derived lane lines must fall on the painted lines of the JPEG. Paint is the brightest
    // thing on a road, so label pixels are brighter than the rest of the masked road, and clearly more so than
    // with the source's 128 px annotation margin left in (labels 16 m off the paint).
    const std::string shared = std::string(SIO_SHARED_DIR) + "/data/aerial-lanes";
    if (!std::filesystem::exists(shared + "/sat_1_lanes.json"))
        GTEST_SKIP() << "needs ../shared/data/aerial-lanes: absent";
    const auto tmp = std::filesystem::temp_directory_path() / "sio_world_dataset_aerial_test";
    std::filesystem::remove_all(tmp);
    std::filesystem::create_directories(tmp / "shifted");
    nlohmann::json doc = nlohmann::json::parse(std::ifstream(shared + "/sat_1_lanes.json"));
    doc["annotation_margin_px"] = 0;
    std::ofstream(tmp / "shifted" / "sat_1_lanes.json") << doc.dump();
    std::filesystem::create_symlink(shared + "/sat_1.jpg", tmp / "shifted" / "sat_1.jpg");
    const double fixed = paint_ratio(shared + "/sat_1_lanes.json", (tmp / "a").string());
    const double shifted = paint_ratio((tmp / "shifted" / "sat_1_lanes.json").string(), (tmp / "b").string());
    std::printf("  label / road brightness: %.3f (margin removed), %.3f (margin left in)\n", fixed, shifted);
    EXPECT_GT(fixed, 1.05);
    EXPECT_GT(fixed - 1, 2 * (shifted - 1));
    std::filesystem::remove_all(tmp);
}

// A synthetic aerial-lanes tile: a 128 m square grey JPEG at 0.125 m/px with a two-way road of one lane each
// way along the middle (centre lines 3.5 m apart) and, north of it and not reaching it, a one-way two-lane road
// running south (no junction: at a crossing one road's outer edges would cut the other's interior lines).
std::string write_synthetic_aerial_tile(const std::filesystem::path& dir) {
    std::filesystem::create_directories(dir);
    const int size = 1024;
    cv::Mat img(size, size, CV_8UC3, cv::Scalar(90, 90, 90));
    if (!cv::imwrite((dir / "sat_t.jpg").string(), img)) throw std::runtime_error("cannot write the test JPEG");
    nlohmann::json nodes = nlohmann::json::array(), edges = nlohmann::json::array();
    const auto chain = [&](double x0, double y0, double x1, double y1) {
        const int first = static_cast<int>(nodes.size()), n = 16;
        for (int k = 0; k <= n; ++k) nodes.push_back({x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n});
        for (int k = 0; k < n; ++k) edges.push_back({first + k, first + k + 1, "way"});
    };
    chain(0, 526, 1023, 526);  // eastbound (rows grow southward)
    chain(1023, 498, 0, 498);  // westbound
    chain(300, 0, 300, 400);   // two southbound lanes 3.5 m (28 px) apart, ending 10 m north of the other road
    chain(328, 0, 328, 400);
    nlohmann::json doc = {
        {"tile", "sat_t.jpg"},           {"meters_per_pixel", 0.125},
        {"image_size_px", {size, size}}, {"corner_lat_lon", {42.35, -71.06}},
        {"annotation_margin_px", 0},     {"lane_graph", {{"nodes_px", nodes}, {"directed_edges", edges}}}};
    const std::string json = (dir / "sat_t_lanes.json").string();
    std::ofstream(json) << doc.dump();
    return json;
}

TEST(Dataset, AerialOuterEdgesCanBeIgnoredInsteadOfLabelled) {
    // --aerial-outer-edges ignore: the labels are those of `none`, and <id>.ignore.png covers exactly the labels
    // that `solid` adds (its extra white solid pixels), dilated by ignore_dilate_px.
    const auto tmp = std::filesystem::temp_directory_path() / "sio_world_dataset_ignore_test";
    std::filesystem::remove_all(tmp);
    const std::string json = write_synthetic_aerial_tile(tmp / "src");
    DatasetConfig cfg;
    cfg.tiles = 12;
    cfg.seed = 5;
    cfg.keep_labels_outside_mask = true;  // the ignore mask is kept outside the road mask; compare like with like
    const auto write = [&](const std::string& name, bool outer_edges, bool ignore) {
        host::hdmap::BoundaryDerivation d;
        d.outer_edges = outer_edges;
        DatasetSource src = source_from_aerial_lanes("sat_t", json, 0.25, d, ignore);
        EXPECT_EQ(src.has_ignore(), ignore);
        src.validation = true;
        EXPECT_EQ(write_dataset({src}, cfg, (tmp / name).string()).val, cfg.tiles);
        return (tmp / name / "val").string();
    };
    const std::string solid = write("solid", true, false), none = write("none", false, false),
                      ign = write("ignore", true, true);
    const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(tmp / "ignore" / "manifest.json"));
    EXPECT_NE(manifest.at("format").get<std::string>().find("<id>.ignore.png"), std::string::npos);
    EXPECT_EQ(manifest.at("ignore_dilate_px").get<int>(), 2);
    const int r = cfg.ignore_dilate_px;
    const cv::Mat grow = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
    int64_t extra_px = 0, ignore_px = 0, ignore_near_extra = 0, interior_px = 0;
    for (int k = 0; k < cfg.tiles; ++k) {
        char id[16];
        std::snprintf(id, sizeof id, "%06d", k);
        const std::string stem = std::string("/") + id;
        EXPECT_FALSE(std::filesystem::exists(solid + stem + ".ignore.png"));
        EXPECT_FALSE(std::filesystem::exists(none + stem + ".ignore.png"));
        ASSERT_TRUE(std::filesystem::exists(ign + stem + ".ignore.png")) << id;
        const cv::Mat ls = cv::imread(solid + stem + ".lanes.png"), ln = cv::imread(none + stem + ".lanes.png");
        const cv::Mat li = cv::imread(ign + stem + ".lanes.png");
        const cv::Mat ignore = cv::imread(ign + stem + ".ignore.png", cv::IMREAD_UNCHANGED);
        // Labels of real imagery are derived from its lane graph by a convention, not exact.
        EXPECT_EQ(nlohmann::json::parse(std::ifstream(solid + stem + ".json")).at("label_source").get<std::string>(),
                  "derived");
        ASSERT_EQ(ignore.type(), CV_8UC1);
        ASSERT_EQ(ignore.size(), ls.size());
        EXPECT_EQ(cv::countNonZero((ignore != 0) & (ignore != 255)), 0);  // 0 / 255 only
        // The labels are exactly those of `none`: no outer edges.
        cv::Mat diff;
        cv::absdiff(li, ln, diff);
        EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << id;
        // What `solid` adds is white solid (file channel G), and every pixel of it is ignored.
        std::vector<cv::Mat> cs, ci;
        cv::split(ls, cs);  // B G R = yellow, white solid, white broken
        cv::split(li, ci);
        for (const int c : {0, 2}) {
            cv::absdiff(cs[c], ci[c], diff);
            EXPECT_EQ(cv::countNonZero(diff), 0) << id << " channel " << c;
        }
        const cv::Mat extra = (cs[1] > 127) & (ci[1] <= 127);
        EXPECT_EQ(cv::countNonZero(extra & (ignore == 0)), 0) << id;
        // ... and the ignored pixels lie within the dilation of those extras (a few pixels can stem from an edge
        // just outside the image, where `solid` labels nothing).
        cv::Mat near_extra;
        cv::dilate(extra, near_extra, grow);
        extra_px += cv::countNonZero(extra);
        ignore_px += cv::countNonZero(ignore);
        ignore_near_extra += cv::countNonZero((ignore > 0) & near_extra);
        // Interior lines (yellow between the two-way lanes, broken between the one-way ones) are not ignored.
        cv::Mat interior = (ci[0] > 127) | (ci[2] > 127);
        interior_px += cv::countNonZero(interior);
        EXPECT_EQ(cv::countNonZero(interior & (ignore > 0)), 0) << id;
    }
    std::printf("  %lld extra solid pixels, %lld ignored, %lld of them near the extras, %lld interior\n",
                static_cast<long long>(extra_px), static_cast<long long>(ignore_px),
                static_cast<long long>(ignore_near_extra), static_cast<long long>(interior_px));
    EXPECT_GT(extra_px, 1000);
    EXPECT_GT(interior_px, 1000);
    EXPECT_GE(ignore_px, (2 * r + 1) * extra_px / 2);  // the dilation widens the 1 px lines
    EXPECT_GE(static_cast<double>(ignore_near_extra), 0.98 * static_cast<double>(ignore_px));
    std::filesystem::remove_all(tmp);
}

TEST(Dataset, AerialUnscoredClassesGetTheirOwnIgnorePlane) {
    // --aerial-unscored-classes solid (with the outer edges ignored): <id>.ignore.png becomes RGB like the labels;
    // R and B are the one-plane mask of `ignore` alone, G (white solid) covers every pixel inside the image.
    const auto tmp = std::filesystem::temp_directory_path() / "sio_world_dataset_unscored_test";
    std::filesystem::remove_all(tmp);
    const std::string json = write_synthetic_aerial_tile(tmp / "src");
    DatasetConfig cfg;
    cfg.tiles = 6;
    cfg.seed = 5;
    const auto write = [&](const std::string& name, std::uint8_t unscored) {
        host::hdmap::BoundaryDerivation d;
        DatasetSource src = source_from_aerial_lanes("sat_t", json, 0.25, d, true, unscored);
        EXPECT_TRUE(src.has_ignore());
        src.validation = true;
        EXPECT_EQ(write_dataset({src}, cfg, (tmp / name).string()).val, cfg.tiles);
        return (tmp / name).string();
    };
    const std::string one = write("edges", 0), three = write("edges-solid", 2);
    const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(three + "/manifest.json"));
    EXPECT_EQ(manifest.at("unscored_classes").at("sat_t"), nlohmann::json::array({"solid"}));
    EXPECT_FALSE(nlohmann::json::parse(std::ifstream(one + "/manifest.json")).contains("unscored_classes"));
    int64_t solid_px = 0, edge_px = 0;
    for (int k = 0; k < cfg.tiles; ++k) {
        char id[16];
        std::snprintf(id, sizeof id, "/val/%06d", k);
        const cv::Mat m1 = cv::imread(one + id + ".ignore.png", cv::IMREAD_UNCHANGED);
        const cv::Mat m3 = cv::imread(three + id + ".ignore.png", cv::IMREAD_UNCHANGED);
        const cv::Mat rgb = cv::imread(three + id + ".rgb.png");
        ASSERT_EQ(m1.type(), CV_8UC1) << id;
        ASSERT_EQ(m3.type(), CV_8UC3) << id;
        std::vector<cv::Mat> c;
        cv::split(m3, c);  // B G R = yellow, white solid, white broken
        cv::Mat diff;
        for (const int ch : {0, 2}) {
            cv::absdiff(c[ch], m1, diff);
            EXPECT_EQ(cv::countNonZero(diff), 0) << id << " file channel " << ch;
        }
        EXPECT_EQ(cv::countNonZero((c[1] != 0) & (c[1] != 255)), 0);
        // G is 255 wherever the tile lies inside the real image (a tile near the image's border is partly
        // outside: nothing is scored there anyway), so it covers the edge mask and every pixel that shows imagery.
        cv::Mat shown;
        cv::cvtColor(rgb, shown, cv::COLOR_BGR2GRAY);
        EXPECT_EQ(cv::countNonZero(m1 & (c[1] == 0)), 0) << id;
        EXPECT_EQ(cv::countNonZero((shown != 0) & (c[1] == 0)), 0) << id;
        EXPECT_GT(cv::countNonZero(shown), 0) << id;
        solid_px += cv::countNonZero(c[1]);
        edge_px += cv::countNonZero(m1);
    }
    EXPECT_GT(edge_px, 0);
    EXPECT_GT(solid_px, 4 * edge_px);
    std::filesystem::remove_all(tmp);
}

TEST(Dataset, RecolourBrokenLinesTurnsAShareOfTheWhiteBrokenYellow) {
    host::hdmap::Map map;
    const host::hdmap::BoundaryType kinds[] = {
        host::hdmap::BoundaryType::kWhiteBroken, host::hdmap::BoundaryType::kWhiteSolid,
        host::hdmap::BoundaryType::kDoubleYellow, host::hdmap::BoundaryType::kCurb};
    for (int i = 0; i < 4000; ++i) {
        host::hdmap::Boundary b;
        b.type = kinds[i % 4];
        b.points_local = {{0.0, 4.0 * i}, {30.0, 4.0 * i}};
        map.boundaries.push_back(b);
    }
    const host::hdmap::Map out = recolour_broken_lines(map, 0.3, 9);
    ASSERT_EQ(out.boundaries.size(), map.boundaries.size());
    int yellow = 0;
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        const auto was = map.boundaries[i].type, now = out.boundaries[i].type;
        if (was != host::hdmap::BoundaryType::kWhiteBroken)
            EXPECT_EQ(now, was) << i;
        else if (now == host::hdmap::BoundaryType::kYellowBroken)
            ++yellow;
        else
            EXPECT_EQ(now, was) << i;
        EXPECT_EQ(out.boundaries[i].points_local, map.boundaries[i].points_local);
    }
    EXPECT_GT(yellow, 260);  // 1000 lines at 0.3: 300 +- 14.5 (1 sigma)
    EXPECT_LT(yellow, 340);
    int again = 0;
    for (const auto& b : recolour_broken_lines(map, 0.3, 9).boundaries)
        again += b.type == host::hdmap::BoundaryType::kYellowBroken;
    EXPECT_EQ(again, yellow) << "the same seed draws the same lines";
}

TEST(Dataset, BrokenToYellowShareRepaintsAndRelabelsTrainingMapsOnly) {
    // The same dataset written twice, without and with every white broken line turned yellow: the tiles sit in
    // the same places (the draws do not depend on the paint), so per pixel the broken labels of the first move to
    // yellow in the second and the paint there turns yellow; the held-out map is written byte for byte alike.
    const auto tmp = std::filesystem::temp_directory_path() / "sio_world_dataset_recolour_test";
    std::filesystem::remove_all(tmp);
    const std::vector<DatasetSource> sources = train_and_val_towns();
    DatasetConfig cfg;
    cfg.tiles = 10;
    cfg.val_share = 0.2;
    const std::string plain = (tmp / "plain").string(), recoloured = (tmp / "recoloured").string();
    write_dataset(sources, cfg, plain);
    cfg.broken_to_yellow_share = 1.0;
    write_dataset(sources, cfg, recoloured);
    EXPECT_EQ(
        nlohmann::json::parse(std::ifstream(recoloured + "/manifest.json")).at("broken_to_yellow_share").get<double>(),
        1.0);
    EXPECT_FALSE(nlohmann::json::parse(std::ifstream(plain + "/manifest.json")).contains("broken_to_yellow_share"));
    const auto read = [](const std::string& path, int flags) {
        const cv::Mat m = cv::imread(path, flags);
        EXPECT_FALSE(m.empty()) << path;
        return m;
    };
    int64_t broken_px = 0, moved_px = 0;
    double net_growth = 0, total_change = 0;  // of red - blue, summed over the training tiles' pixels
    for (const std::string split : {"train", "val"})
        for (int k = 0; k < (split == "train" ? 8 : 2); ++k) {
            char id[16];
            std::snprintf(id, sizeof id, "/%06d", k);
            const std::string a = plain + "/" + split + id, b = recoloured + "/" + split + id;
            std::vector<cv::Mat> la, lb;  // B G R = yellow, white solid, white broken
            cv::split(read(a + ".lanes.png", cv::IMREAD_COLOR), la);
            cv::split(read(b + ".lanes.png", cv::IMREAD_COLOR), lb);
            if (split == "val") {
                for (const std::string ext : {".lanes.png", ".rgb.png"}) {
                    cv::Mat diff;
                    cv::absdiff(read(a + ext, cv::IMREAD_COLOR), read(b + ext, cv::IMREAD_COLOR), diff);
                    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0)
                        << b << ext << ": a held-out map is never recoloured";
                }
                continue;
            }
            EXPECT_EQ(cv::countNonZero(lb[2]), 0) << b << ": no white broken label is left";
            const cv::Mat broken = la[2] > 0;
            broken_px += cv::countNonZero(broken);
            moved_px += cv::countNonZero(broken & (lb[0] > 0));
            cv::Mat solid_diff;
            cv::absdiff(la[1], lb[1], solid_diff);
            EXPECT_EQ(cv::countNonZero(solid_diff), 0) << b << ": white solid labels stay";
            // The images differ only around the paint that turned yellow: red - blue grows there (yellow paint is
            // ~130 redder than blue, white ~4); the JPEG step spreads the change over its 8 x 8 blocks and rings a
            // little the other way.
            std::vector<cv::Mat> ra, rb;
            cv::split(read(a + ".rgb.png", cv::IMREAD_COLOR), ra);
            cv::split(read(b + ".rgb.png", cv::IMREAD_COLOR), rb);
            cv::Mat da, db, grow;
            cv::subtract(ra[2], ra[0], da, cv::noArray(), CV_32F);
            cv::subtract(rb[2], rb[0], db, cv::noArray(), CV_32F);
            grow = db - da;
            net_growth += cv::sum(grow)[0];
            total_change += cv::sum(cv::abs(grow))[0];
        }
    EXPECT_GT(broken_px, 500) << "the training town has white broken lines to recolour";
    EXPECT_EQ(moved_px, broken_px) << "every broken label pixel is a yellow one now";
    EXPECT_GT(net_growth, 5.0 * broken_px) << "the dashes turned yellow";
    EXPECT_GT(net_growth, 0.35 * total_change) << "and less changed the other way (3 : 1 at least)";
    std::filesystem::remove_all(tmp);
}

TEST(Dataset, UnscoreLaneKindsPicksTheBoundariesOnlyThoseLanesHave) {
    // Three lanes side by side: a vehicle lane (boundaries 0 | 1), a bike lane (1 | 2), another bike lane (2 | 3).
    DatasetSource src;
    for (int i = 0; i < 4; ++i) {
        host::hdmap::Boundary b;
        b.type = i == 2 ? host::hdmap::BoundaryType::kYellowBroken : host::hdmap::BoundaryType::kWhiteSolid;
        b.points_local = {{0.0, 2.0 * i}, {50.0, 2.0 * i}};
        src.map.boundaries.push_back(b);
    }
    const char* kinds[] = {"VEHICLE", "BIKE", "BIKE"};
    for (int i = 0; i < 3; ++i) {
        host::hdmap::Lane l;
        l.kind = kinds[i];
        l.right = {i};
        l.left = {i + 1};
        src.map.lanes.push_back(l);
    }
    EXPECT_EQ(unscore_lane_kinds(src, {"BIKE"}), 2);
    EXPECT_EQ(src.unlabelled_boundaries, (std::vector<int>{2, 3})) << "boundary 1 is the vehicle lane's too";
    EXPECT_TRUE(src.has_ignore());
    DatasetSource none = src;
    none.unlabelled_boundaries.clear();
    EXPECT_EQ(unscore_lane_kinds(none, {"TRAM"}), 0);
    EXPECT_FALSE(none.has_ignore());
}

TEST(Dataset, UnlabelledBoundariesKeepTheirPaintAndLeaveLabelsAndScoring) {
    // A town written twice, the second time with the boundaries only "bike" lanes have unlabelled (a third of its
    // lanes called bike lanes): the same images; labels only lose pixels, and every lost one is in the ignore
    // mask; no label pixel that stays is ignored; the ignore mask lies near the lost lines (dilated by 2 px).
    const auto tmp = std::filesystem::temp_directory_path() / "sio_world_dataset_unscored_kinds_test";
    std::filesystem::remove_all(tmp);
    DatasetSource src = town_source(1, true);
    for (std::size_t i = 0; i < src.map.lanes.size(); i += 3) src.map.lanes[i].kind = "bike";
    DatasetConfig cfg;
    cfg.tiles = 8;
    const std::string plain = (tmp / "plain").string(), unscored = (tmp / "unscored").string();
    write_dataset({src}, cfg, plain);
    ASSERT_GT(unscore_lane_kinds(src, {"bike"}), 10);
    write_dataset({src}, cfg, unscored);
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(unscored + "/manifest.json"))
                  .at("unlabelled_boundaries")
                  .at(src.name)
                  .get<std::size_t>(),
              src.unlabelled_boundaries.size());
    int64_t lost_px = 0, kept_px = 0, ignored_px = 0;
    for (int k = 0; k < cfg.tiles; ++k) {
        char id[16];
        std::snprintf(id, sizeof id, "/val/%06d", k);
        const cv::Mat ra = cv::imread(plain + id + ".rgb.png"), rb = cv::imread(unscored + id + ".rgb.png");
        cv::Mat diff;
        cv::absdiff(ra, rb, diff);
        EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << id << ": the paint stays";
        cv::Mat la, lb;
        cv::cvtColor(cv::imread(plain + id + ".lanes.png"), la, cv::COLOR_BGR2GRAY);
        cv::cvtColor(cv::imread(unscored + id + ".lanes.png"), lb, cv::COLOR_BGR2GRAY);
        const cv::Mat ignore = cv::imread(unscored + id + ".ignore.png", cv::IMREAD_UNCHANGED);
        ASSERT_EQ(ignore.type(), CV_8UC1) << id;
        EXPECT_EQ(cv::countNonZero((lb != 0) & (la == 0)), 0) << id << ": no label appears";
        const cv::Mat lost = (la != 0) & (lb == 0);
        lost_px += cv::countNonZero(lost);
        kept_px += cv::countNonZero(lb);
        EXPECT_EQ(cv::countNonZero(lost & (ignore == 0)), 0) << id << ": every lost label pixel is ignored";
        EXPECT_EQ(cv::countNonZero((lb != 0) & (ignore != 0)), 0) << id << ": no kept label pixel is ignored";
        cv::Mat near_lost;
        cv::dilate(lost, near_lost, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
        ignored_px += cv::countNonZero(ignore);
        // Inside the road mask (outside it the labels are dropped anyway, the ignore mask is not), less its outer
        // 2 px: a line just outside the mask has no label, yet its ignore band (grown 2 px) reaches in.
        cv::Mat road;
        cv::cvtColor(rb, road, cv::COLOR_BGR2GRAY);
        road = road != 0;
        cv::erode(road, road, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
        const cv::Mat ignored_on_road = (ignore != 0) & road;
        EXPECT_LE(cv::countNonZero(ignored_on_road & (near_lost == 0)), cv::countNonZero(ignored_on_road) / 10)
            << id << ": the ignore mask is the lost lines, grown";
    }
    EXPECT_GT(lost_px, 1000);
    EXPECT_GT(kept_px, lost_px / 2) << "the other lanes keep their labels";
    EXPECT_GT(ignored_px, 2 * lost_px) << "grown by the dilation";
    std::filesystem::remove_all(tmp);
}

}  // namespace
