#include "host/mapper/lane_points.h"

#include <string>

#include "host/mapper/error.h"

namespace host::mapper {

void append_lane_points(const LaneImage& image, int32_t image_index, float threshold, std::vector<LanePoint>& out) {
    const size_t plane = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
    if (image.width <= 0 || image.height <= 0 || image.width != image.geometry.width_px ||
        image.height != image.geometry.height_px || image.prob.size() != kLaneClasses * plane)
        throw Error("append_lane_points: lane image " + std::to_string(image_index) + " is " +
                    std::to_string(image.width) + "x" + std::to_string(image.height) + " with " +
                    std::to_string(image.prob.size()) + " values, geometry " + std::to_string(image.geometry.width_px) +
                    "x" + std::to_string(image.geometry.height_px) +
                    ": expected 3 x width x height values and matching sizes");
    for (int row = 0; row < image.height; ++row)
        for (int col = 0; col < image.width; ++col) {
            const size_t at = static_cast<size_t>(row) * static_cast<size_t>(image.width) + static_cast<size_t>(col);
            int best = 0;
            for (int c = 1; c < kLaneClasses; ++c)
                if (image.prob[c * plane + at] > image.prob[best * plane + at]) best = c;
            const float p = image.prob[static_cast<size_t>(best) * plane + at];
            if (!(p >= threshold)) continue;  // NaN never passes
            out.push_back({image.geometry.pixel_centre_to_local(col, row), p, static_cast<int8_t>(best), image_index});
        }
}

}  // namespace host::mapper
