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

TEST(Dataset, WritesSamplesInTheTrainerFormatWithHeldOutMaps) {
    const std::string dir = (std::filesystem::temp_directory_path() / "sio_world_dataset_test").string();
    std::filesystem::remove_all(dir);
    std::vector<DatasetSource> sources;
    sources.push_back(town_source(1, false));
    sources.push_back(town_source(2, true));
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
            // The tile is road-aligned and centred on its road: the fitted road passes near the centre.
            EXPECT_LT(std::abs(j.at("coeffs")[0].get<double>()), 0.2);
        }
    EXPECT_GE(labelled, 10);
    EXPECT_TRUE(std::filesystem::exists(dir + "/manifest.json"));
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
    if (!std::filesystem::exists(shared + "/sat_1_lanes.json")) GTEST_SKIP() << "needs ../shared/data/aerial-lanes: absent";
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

}  // namespace
