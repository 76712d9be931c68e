#include "host/eval/report.h"

#include <gtest/gtest.h>

#include "test_maps.h"

using namespace host::eval;
using eval_test::line;

namespace {

Report worked_example() {
    const std::vector<EvalPolyline> gt = {line({0, 0}, {10, 0}, LaneClass::kWhiteBroken),
                                          line({0, 3.5}, {10, 3.5}, LaneClass::kWhiteSolid),
                                          line({0, 7}, {10, 7}, LaneClass::kYellow)};
    const std::vector<EvalPolyline> built = {line({0, 0.1}, {10, 0.1}, LaneClass::kWhiteBroken),
                                             line({10, 4.7}, {0, 4.7}, LaneClass::kYellow),
                                             line({0, 20}, {10, 20}, LaneClass::kWhiteBroken)};
    return evaluate_maps(built, gt);
}

}  // namespace

TEST(Report, Json) {
    Report r = worked_example();
    PixelAccumulator acc;
    const std::vector<float> prob(12, 0.0f);
    const std::vector<uint8_t> label = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    acc.add(prob, Layout::kHWC, label, Layout::kHWC, 2, 2);
    r.pixel = acc.result();
    const nlohmann::json j = to_json(r);
    EXPECT_EQ(j["options"]["gate_m"], 2.0);
    EXPECT_EQ(j["options"]["objective"], "miss_penalty");
    EXPECT_EQ(j["options"]["split"], "anchored");
    EXPECT_EQ(j["map"]["matched"], 4);
    EXPECT_NEAR(j["map"]["coverage_pct"].get<double>(), 200.0 / 3.0, 1e-12);
    EXPECT_NEAR(j["map"]["mean_vertex_distance_m"].get<double>(), 0.65, 1e-12);
    ASSERT_EQ(j["map"]["accuracy"].size(), 3u);
    EXPECT_EQ(j["map"]["accuracy"][0]["theta_m"], 0.25);
    EXPECT_TRUE(j["map"]["per_class"]["yellow"]["mean_vertex_distance_m"].is_null());  // NaN -> null
    EXPECT_EQ(j["map"]["confusion"]["counts"][1][2], 2);
    EXPECT_EQ(j["map"]["type_accuracy_pct"]["white_solid"], 0.0);
    // The precision side: the old key stays beside the new one; NaN -> null.
    EXPECT_NEAR(j["map"]["edge_precision_pct"].get<double>(), 200.0 / 3.0, 1e-12);
    EXPECT_EQ(j["map"]["edge_precision_pct"], j["map"]["matched_constructed_pct"]);
    const nlohmann::json& prec = j["map"]["precision"];
    for (const char* key :
         {"constructed_edges", "matched_constructed_edges", "edge_precision_pct", "edge_f_score_pct",
          "constructed_lines", "ground_truth_lines", "constructed_length_m", "ground_truth_length_m", "length_ratio",
          "matched_ground_truth_lines", "fragmentation", "median_constructed_length_m"}) {
        EXPECT_TRUE(prec["total"].contains(key)) << key;
        for (const char* cls : {"white_broken", "white_solid", "yellow"})
            EXPECT_TRUE(prec["per_class"][cls].contains(key)) << cls << " " << key;
    }
    EXPECT_EQ(prec["total"]["constructed_edges"], 6);
    EXPECT_EQ(prec["total"]["matched_constructed_edges"], 4);
    EXPECT_NEAR(prec["total"]["edge_f_score_pct"].get<double>(), 200.0 / 3.0, 1e-12);
    EXPECT_NEAR(prec["total"]["length_ratio"].get<double>(), 1.0, 1e-12);
    EXPECT_EQ(prec["total"]["fragmentation"], 1.0);
    EXPECT_NEAR(prec["total"]["median_constructed_length_m"].get<double>(), 10.0, 1e-12);
    EXPECT_NEAR(prec["per_class"]["white_broken"]["length_ratio"].get<double>(), 2.0, 1e-12);
    EXPECT_EQ(prec["per_class"]["white_broken"]["edge_precision_pct"], 50.0);
    EXPECT_TRUE(prec["per_class"]["white_solid"]["edge_precision_pct"].is_null());
    EXPECT_TRUE(prec["per_class"]["white_solid"]["median_constructed_length_m"].is_null());
    EXPECT_TRUE(prec["per_class"]["yellow"]["fragmentation"].is_null());
    ASSERT_EQ(j["chamfer"].size(), 3u);
    EXPECT_EQ(j["chamfer"][0]["per_class"]["white_broken"]["predicted_points"], 82);  // 41 samples per 10 m
    EXPECT_NEAR(j["chamfer"][0]["per_class"]["white_broken"]["precision"].get<double>(), 0.5, 1e-12);
    EXPECT_EQ(j["pixel"]["images"], 1);
    EXPECT_EQ(j["pixel"]["per_class"]["white_broken"]["fn"], 1);
    EXPECT_EQ(j["pixel"]["per_class"]["white_broken"]["iou"], 0.0);
    EXPECT_TRUE(j["pixel"]["per_class"]["yellow"]["iou"].is_null());
    // Round trip through text: valid JSON.
    EXPECT_EQ(nlohmann::json::parse(j.dump()), j);
}

TEST(Report, Markdown) {
    const std::string md = to_markdown(worked_example());
    EXPECT_NE(md.find("| C_m | 66.67 % | |"), std::string::npos) << md;
    EXPECT_NE(md.find("| A_m(0.25 m) | 33.33 % | 50.00 % |"), std::string::npos) << md;
    EXPECT_NE(md.find("| A_m(1.5 m) | 66.67 % | 100.00 % |"), std::string::npos) << md;
    EXPECT_NE(md.find("| D_v | 0.6500 m | |"), std::string::npos) << md;
    EXPECT_NE(md.find("| yellow | 2 | 0 | 0.00 % | n/a | n/a |"), std::string::npos) << md;
    EXPECT_NE(md.find("| white_solid | 0 | 0 | 2 |"), std::string::npos) << md;
    EXPECT_NE(md.find("| edge precision | 66.67 % | |"), std::string::npos) << md;
    EXPECT_NE(md.find("| total | 66.67 % | 66.67 % | 66.67 % | 1.0000 | 1.00 | 10.00 m |"), std::string::npos) << md;
    EXPECT_NE(md.find("| white_broken | 100.00 % | 50.00 % | 66.67 % | 2.0000 | 1.00 | 10.00 m |"), std::string::npos)
        << md;
    EXPECT_NE(md.find("| white_solid | 100.00 % | n/a | 0.00 % | 0.0000 | 1.00 | n/a |"), std::string::npos) << md;
    EXPECT_NE(md.find("| yellow | 0.00 % | 100.00 % | 0.00 % | 1.0000 | n/a | 10.00 m |"), std::string::npos) << md;
    EXPECT_NE(md.find("## Chamfer"), std::string::npos);
    EXPECT_EQ(md.find("## Pixel"), std::string::npos);  // not set
}
