#include "host/imagery/image_io.h"

#include "host/imagery/imagery.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <vector>

namespace host::imagery::detail {

bool decode_image(const std::string& path, Decoded& out) {
    out = {};
    cv::Mat raw;
    try {
        raw = cv::imread(path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        return false;  // some codecs throw on truncated data instead of returning an empty image
    }
    if (raw.empty()) return false;
    if (raw.depth() == CV_16U) raw.convertTo(raw, CV_8U, 1.0 / 257.0);
    if (raw.depth() != CV_8U) return false;
    switch (raw.channels()) {
        case 1: cv::cvtColor(raw, out.rgb, cv::COLOR_GRAY2RGB); break;
        case 2: {  // grey + alpha (OpenCV decodes it as 2 channels for some codecs)
            std::vector<cv::Mat> ch;
            cv::split(raw, ch);
            cv::cvtColor(ch[0], out.rgb, cv::COLOR_GRAY2RGB);
            out.valid = ch[1];
            break;
        }
        case 3: cv::cvtColor(raw, out.rgb, cv::COLOR_BGR2RGB); break;
        case 4:
            cv::cvtColor(raw, out.rgb, cv::COLOR_BGRA2RGB);
            cv::extractChannel(raw, out.valid, 3);
            break;
        default: return false;
    }
    return true;
}

void write_rgb(const std::string& path, const cv::Mat& rgb, int jpeg_quality) {
    const std::filesystem::path p(path);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
    bool ok = false;
    try {
        ok = cv::imwrite(path, bgr, params);
    } catch (const cv::Exception& e) { throw Error(path + ": cannot write (" + e.msg + ")"); }
    if (!ok) throw Error(path + ": cannot write");
}

}  // namespace host::imagery::detail
