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
    EXPECT_THROW(write_dataset({town_source(3, true)}, cfg, dir), Error) << "nothing left to train on";
    std::filesystem::remove_all(dir);
}

}  // namespace
