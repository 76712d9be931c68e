// aerial_overlay [--schematic] <sat_N_lanes.json> <out.jpg> [col row size_px]: draws the derived boundary labels
// (white broken = cyan, white solid = white, yellow = yellow; 3 px at 0.125 m/px) over the real image, for
// looking at the derivation (docs/design/hdmap.md). Not a test; the imagery is evaluation-only, keep that output
// local. --schematic draws over a dark ground instead, with the source's lane centre lines (red: lanes, with a
// tick at every node pointing in the direction of travel; dim magenta: intersection links): no imagery, so the
// picture can go into docs/.
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/rasterize.h"

int main(int argc, char** argv) {
    const bool schematic = argc > 1 && std::string(argv[1]) == "--schematic";
    if (schematic) --argc, ++argv;
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s [--schematic] sat_N_lanes.json out.jpg [col row size_px]\n", argv[0]);
        return 2;
    }
    try {
        const std::string json = argv[1];
        const auto tile = host::hdmap::read_aerial_lanes(json);
        const std::string image_path = json.substr(0, json.find_last_of('/') + 1) + tile.image;
        cv::Mat image;
        if (schematic) {
            image = cv::Mat(tile.height_px, tile.width_px, CV_8UC3, cv::Scalar(40, 40, 40));
            const auto px = [&](const Eigen::Vector2d& m) {  // metres -> pixel (inverse of pixel_to_m)
                return cv::Point2d(m.x() / tile.m_per_px + 0.5 * tile.width_px,
                                   0.5 * tile.height_px - m.y() / tile.m_per_px);
            };
            for (const auto& e : tile.graph.edges) {
                const cv::Point2d a = px(tile.graph.nodes_m[static_cast<size_t>(e.from)]);
                const cv::Point2d b = px(tile.graph.nodes_m[static_cast<size_t>(e.to)]);
                const cv::Scalar colour = e.is_link ? cv::Scalar(120, 60, 120) : cv::Scalar(60, 60, 230);
                cv::line(image, a, b, colour, 1, cv::LINE_AA);
                const cv::Point2d d = b - a;
                const double n = std::hypot(d.x, d.y);
                if (!e.is_link && n > 1) {  // an arrow barb at the edge's end: the direction of travel
                    const cv::Point2d u = d / n, v(-u.y, u.x);
                    cv::line(image, b, b - 6 * u + 4 * v, colour, 1, cv::LINE_AA);
                    cv::line(image, b, b - 6 * u - 4 * v, colour, 1, cv::LINE_AA);
                }
            }
        } else {
            image = cv::imread(image_path, cv::IMREAD_COLOR);
            if (image.empty()) throw host::hdmap::Error(image_path + ": cannot read the image");
        }
        const auto map = host::hdmap::aerial_lanes_map(tile);
        host::hdmap::RasterOptions opt;
        opt.line_width_px = 3;
        const cv::Mat labels = host::hdmap::rasterize_lanes(
            map,
            host::hdmap::aerial_tile_geometry(tile, 0.5 * tile.width_px, 0.5 * tile.height_px, tile.width_px,
                                              tile.m_per_px),
            opt);
        const cv::Vec3b colours[3] = {{255, 255, 0}, {255, 255, 255}, {0, 220, 255}};  // BGR
        for (int r = 0; r < image.rows; ++r)
            for (int c = 0; c < image.cols; ++c)
                for (int k = 0; k < 3; ++k)
                    if (labels.at<cv::Vec3b>(r, c)[k]) image.at<cv::Vec3b>(r, c) = colours[k];
        if (argc >= 6) {
            const int col = std::stoi(argv[3]), row = std::stoi(argv[4]), size = std::stoi(argv[5]);
            image = image(cv::Rect(col, row, size, size) & cv::Rect(0, 0, image.cols, image.rows)).clone();
        }
        if (!cv::imwrite(argv[2], image)) throw host::hdmap::Error(std::string(argv[2]) + ": cannot write");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
