#pragma once
// Training samples on disk (format: docs/design/training.md, "Data format"):
//   <root>/<split>/<id>.rgb.png    masked tile, RGB, image_size x image_size
//   <root>/<split>/<id>.lanes.png  label, RGB channels = white broken, white solid, yellow; 0 or 255
//   <root>/<split>/<id>.json       {"coeffs": [c0, c1, c2], "lanes": n, "label_source": "exact" | "derived", ...}
//                                  (label_source optional, default exact; other keys are ignored)
//   <root>/<split>/<id>.ignore.png optional, 0 / 255: pixels excluded from the loss and the metrics; 8-bit gray
//                                  (all classes) or RGB like the label (one channel per class)
#include <cstdint>
#include <string>
#include <vector>

#include "tools/train/error.h"

namespace sio_train {

// One decoded sample: HWC uint8 image and label planes, road coefficients, lane count (-1 when absent).
struct Sample {
    std::string id;
    int64_t size = 0;             // image_size
    std::vector<uint8_t> rgb;     // size x size x 3, RGB
    std::vector<uint8_t> lanes;   // size x size x 3, 0 or 1 per class
    std::vector<uint8_t> ignore;  // size x size x ignore_channels, 1 = not scored; empty when the sample has none
    int ignore_channels = 0;      // 1: one plane for all classes; 3: one per class (HWC)
    std::vector<float> coeffs;    // road_coefficients
    int64_t lane_count = -1;
    bool derived_labels = false;  // the sidecar's label_source is "derived" (absent or "exact": false)
};

class Dataset {
public:
    // Lists <root>/<split>/*.json (sorted by id); each must have its two PNGs (only the image when
    // `labels` is false). Throws Error naming the folder when it is missing or empty, or the missing file.
    Dataset(const std::string& root, const std::string& split, int64_t image_size, int64_t road_coefficients,
            bool labels = true);

    int64_t size() const { return static_cast<int64_t>(ids_.size()); }
    const std::string& id(int64_t i) const { return ids_.at(static_cast<size_t>(i)); }
    const std::string& dir() const { return dir_; }
    bool has_ignore(int64_t i) const { return has_ignore_.at(static_cast<size_t>(i)); }  // <id>.ignore.png exists

    // Decodes sample i (thread-safe). `labels` false skips the label PNG and the ignore mask (inference),
    // which is read (looked up once, in the constructor) when present. Throws Error naming
    // the file on a decode failure, a wrong size, or a bad JSON sidecar.
    Sample load(int64_t i, bool labels = true) const;

private:
    std::string dir_;
    int64_t image_size_, road_coefficients_;
    std::vector<std::string> ids_;
    std::vector<bool> has_ignore_;
};

}  // namespace sio_train
