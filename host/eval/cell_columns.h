#pragma once
// Items sorted by grid cell (cx, cy), found by cell: the start of each column cx in a dense table, then a binary
// search on cy inside the column. A binary search over all items (what the Chamfer grid and the node-pair search
// did) costs log2(items) probes, most of them cache misses on a 300 km map; a column holds a few hundred items.
// Not part of the public API.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace host::eval::detail {

class CellColumns {
public:
    CellColumns() = default;
    // items: sorted by cx first; cx_of(item) its column.
    template <typename Item, typename CxOf>
    CellColumns(const std::vector<Item>& items, const CxOf& cx_of) {
        if (items.empty()) return;
        first_cx_ = cx_of(items.front());
        const int64_t last_cx = cx_of(items.back());
        // Dense while the columns are not many more than the items (always, for a region's points); a scatter of
        // far-apart points keeps one column and the search inside it (the old cost, never a huge table).
        const auto width = static_cast<uint64_t>(last_cx - first_cx_) + 1;
        if (last_cx < first_cx_ || width > 4 * static_cast<uint64_t>(items.size()) + 1024) {
            dense_ = false;
            return;
        }
        start_.assign(static_cast<size_t>(width) + 1, 0);
        for (const Item& it : items) ++start_[static_cast<size_t>(cx_of(it) - first_cx_) + 1];
        for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    }

    // [first, last) of the items in column cx (all items when the table is not dense: the caller's search then
    // runs over everything, as a plain binary search would).
    std::pair<size_t, size_t> column(int64_t cx, size_t items) const {
        if (!dense_) return {0, items};
        if (start_.empty() || cx < first_cx_ || cx - first_cx_ >= static_cast<int64_t>(start_.size()) - 1)
            return {0, 0};
        const auto c = static_cast<size_t>(cx - first_cx_);
        return {start_[c], start_[c + 1]};
    }

private:
    bool dense_ = true;
    int64_t first_cx_ = 0;
    std::vector<size_t> start_;
};

}  // namespace host::eval::detail
