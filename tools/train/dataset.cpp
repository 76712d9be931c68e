#include "tools/train/dataset.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/train/model.h"

namespace sio_train {
namespace fs = std::filesystem;

namespace {

constexpr const char* kJsonSuffix = ".json";

cv::Mat read_rgb(const std::string& path, int64_t size) {
    cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) throw Error(path + ": cannot decode the PNG");
    if (bgr.rows != size || bgr.cols != size) {
        throw Error(path + ": is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", expected " +
                    std::to_string(size) + "x" + std::to_string(size));
    }
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return rgb;
}

}  // namespace

Dataset::Dataset(const std::string& root, const std::string& split, int64_t image_size, int64_t road_coefficients,
                 bool labels)
    : dir_((fs::path(root) / split).string()), image_size_(image_size), road_coefficients_(road_coefficients) {
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) throw Error(dir_ + ": no such dataset folder");
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
        const std::string name = e.path().filename().string();
        if (!e.is_regular_file() || name.size() <= 5 || name.substr(name.size() - 5) != kJsonSuffix) continue;
        const std::string id = name.substr(0, name.size() - 5);
        for (const char* suffix : {".rgb.png", ".lanes.png"}) {
            if (!labels && std::string(suffix) == ".lanes.png") continue;
            if (!fs::exists(fs::path(dir_) / (id + suffix)))
                throw Error((fs::path(dir_) / (id + suffix)).string() + ": missing");
        }
        ids_.push_back(id);
    }
    std::sort(ids_.begin(), ids_.end());
    if (ids_.empty()) throw Error(dir_ + ": no samples (<id>.json with <id>.rgb.png and <id>.lanes.png)");
    for (const std::string& id : ids_) has_ignore_.push_back(fs::exists(fs::path(dir_) / (id + ".ignore.png")));
}

Sample Dataset::load(int64_t i, bool labels) const {
    Sample s;
    s.id = id(i);
    s.size = image_size_;
    const std::string base = (fs::path(dir_) / s.id).string();
    {
        const std::string path = base + kJsonSuffix;
        std::ifstream in(path);
        std::stringstream text;
        text << in.rdbuf();
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(text.str());
            const auto& c = j.at("coeffs");
            if (!c.is_array() || static_cast<int64_t>(c.size()) != road_coefficients_) throw std::runtime_error("size");
            for (const auto& v : c) s.coeffs.push_back(v.get<float>());
            if (j.contains("lanes")) s.lane_count = j.at("lanes").get<int64_t>();
            if (j.contains("label_source")) {
                const std::string kind = j.at("label_source").get<std::string>();
                if (kind != "exact" && kind != "derived") throw std::runtime_error("label_source");
                s.derived_labels = kind == "derived";
            }
        } catch (const std::exception&) {
            throw Error(path + ": expected {\"coeffs\": [" + std::to_string(road_coefficients_) +
                        " numbers], \"lanes\": integer, \"label_source\": \"exact\" or \"derived\"}");
        }
    }
    const cv::Mat rgb = read_rgb(base + ".rgb.png", image_size_);
    s.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
    if (labels) {
        const cv::Mat lanes = read_rgb(base + ".lanes.png", image_size_);
        s.lanes.resize(lanes.total() * 3);
        for (size_t k = 0; k < s.lanes.size(); ++k) s.lanes[k] = lanes.data[k] > 127 ? 1 : 0;
        if (has_ignore(i)) {
            const std::string path = base + ".ignore.png";
            cv::Mat ignore = cv::imread(path, cv::IMREAD_UNCHANGED);
            if (ignore.empty()) throw Error(path + ": cannot decode the PNG");
            if (ignore.depth() != CV_8U || (ignore.channels() != 1 && ignore.channels() != 3))
                throw Error(path + ": expected an 8-bit gray or RGB PNG");
            if (ignore.rows != image_size_ || ignore.cols != image_size_ || !ignore.isContinuous())
                throw Error(path + ": is " + std::to_string(ignore.cols) + "x" + std::to_string(ignore.rows) +
                            ", expected " + std::to_string(image_size_) + "x" + std::to_string(image_size_));
            if (ignore.channels() == 3) cv::cvtColor(ignore, ignore, cv::COLOR_BGR2RGB);  // channel c = class c
            s.ignore_channels = ignore.channels();
            s.ignore.resize(ignore.total() * static_cast<size_t>(ignore.channels()));
            for (size_t k = 0; k < s.ignore.size(); ++k) s.ignore[k] = ignore.data[k] > 127 ? 1 : 0;
        }
    }
    return s;
}

}  // namespace sio_train
