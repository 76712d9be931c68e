#include "tools/train/synthetic.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "tools/train/model.h"

namespace sio_train {
namespace {

struct Line {
    double offset_px;  // from the road centre, along the image's -v (up)
    int cls;           // 0 white broken, 1 white solid, 2 yellow
};

}  // namespace

void make_synthetic(const std::string& root, const std::string& split, int64_t count, int64_t size, uint64_t seed) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(root) / split;
    fs::create_directories(dir);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = static_cast<int>(size);
    const double half = static_cast<double>(size) / 2.0, centre = (static_cast<double>(size) - 1.0) / 2.0;
    const double lane_px = 14.0 * static_cast<double>(size) / 256.0;  // 3.5 m at 0.25 m/px
    for (int64_t i = 0; i < count; ++i) {
        const double c0 = 0.2 * (u(rng) - 0.5), c1 = 0.4 * (u(rng) - 0.5), c2 = 0.6 * (u(rng) - 0.5);
        const int lanes = 1 + static_cast<int>(u(rng) * 3.0);  // 1..3 driving lanes
        std::vector<Line> lines{{-lanes * lane_px / 2, 1}, {lanes * lane_px / 2, 1}};
        for (int k = 1; k < lanes; ++k) lines.push_back({(k - lanes / 2.0) * lane_px, u(rng) < 0.3 ? 2 : 0});
        const double dash_phase = u(rng) * 48.0;

        cv::Mat image(n, n, CV_8UC3), label = cv::Mat::zeros(n, n, CV_8UC3);
        cv::randu(image, cv::Scalar(40, 60, 30), cv::Scalar(110, 140, 90));
        cv::Mat road_mask = cv::Mat::zeros(n, n, CV_8U);
        const auto v_at = [&](double u_px, double offset) {
            const double x = (u_px - centre) / half, y = c0 + c1 * x + c2 * x * x;
            return centre - y * half - offset;
        };
        const double road_half = lanes * lane_px / 2 + 3.0;
        for (int col = 0; col < n; ++col) {
            const int top = static_cast<int>(std::floor(v_at(col, road_half))),
                      bottom = static_cast<int>(std::ceil(v_at(col, -road_half)));
            for (int row = std::max(0, top); row <= std::min(n - 1, bottom); ++row) {
                road_mask.at<uint8_t>(row, col) = 255;
                const int g = 90 + static_cast<int>(u(rng) * 30);
                image.at<cv::Vec3b>(row, col) =
                    cv::Vec3b(static_cast<uint8_t>(g), static_cast<uint8_t>(g), static_cast<uint8_t>(g + 5));
            }
        }
        for (const Line& line : lines) {
            const cv::Scalar paint = line.cls == 2 ? cv::Scalar(40, 190, 220) : cv::Scalar(235, 235, 235);  // BGR
            const cv::Scalar tag = line.cls == 0   ? cv::Scalar(0, 0, 255)
                                   : line.cls == 1 ? cv::Scalar(0, 255, 0)
                                                   : cv::Scalar(255, 0, 0);
            for (int col = 0; col + 1 < n; ++col) {
                if (line.cls == 0 && std::fmod(col + dash_phase, 48.0) >= 24.0) continue;  // dashes 24 px on, 24 off
                const cv::Point a(col, static_cast<int>(std::lround(v_at(col, line.offset_px))));
                const cv::Point b(col + 1, static_cast<int>(std::lround(v_at(col + 1, line.offset_px))));
                cv::line(image, a, b, paint, 2, cv::LINE_AA);
                cv::line(label, a, b, tag, 1, cv::LINE_8);
            }
        }
        image.setTo(cv::Scalar(0, 0, 0), road_mask == 0);
        char id[32];
        std::snprintf(id, sizeof id, "syn%05lld", static_cast<long long>(i));
        const std::string base = (dir / id).string();
        if (!cv::imwrite(base + ".rgb.png", image) || !cv::imwrite(base + ".lanes.png", label)) {
            throw Error(base + ".*.png: cannot write");
        }
        std::ofstream(base + ".json") << nlohmann::json{{"coeffs", {c0, c1, c2}}, {"lanes", lines.size()}}.dump()
                                      << "\n";
    }
}

}  // namespace sio_train
