#pragma once
// Internal to host/imagery: decoding image files to RGB + validity with OpenCV, and encoding RGB tiles.
#include <opencv2/core.hpp>

#include <string>

namespace host::imagery::detail {

struct Decoded {
    cv::Mat rgb;    // CV_8UC3, R, G, B order
    cv::Mat valid;  // CV_8UC1, 0 where alpha is 0; empty when the file has no alpha
};

// Grey, grey + alpha, BGR and BGRA files, 8 or 16 bit (16 bit is scaled by 1/257: 65535 -> 255).
// Returns false (and leaves `out` empty) when OpenCV cannot decode the file.
bool decode_image(const std::string& path, Decoded& out);

// Writes an RGB image as PNG or JPEG (by the path's extension), creating parent folders; throws on failure.
void write_rgb(const std::string& path, const cv::Mat& rgb, int jpeg_quality);

}  // namespace host::imagery::detail
