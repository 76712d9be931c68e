#pragma once
#include "common/temp_dir.h"
// Point sets and helpers shared by the mapper tests.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace mapper_test {

// n points uniform in a side x side square, interleaved x, y.
inline std::vector<double> uniform_points(size_t n, double side, uint32_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, side);
    std::vector<double> xy(2 * n);
    for (double& v : xy) v = u(rng);
    return xy;
}

// Lane-marking-like points: roads of 4 parallel boundaries 3.5 m apart, 10 points per metre with jitter
// sigma_m, some dashed (3 m paint, 6 m gap), plus 1% clutter, shuffled. Mirrors gen_lanes.py in miniature.
inline std::vector<double> lane_points(size_t n, uint32_t seed, double sigma_m = 0.08) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> jitter(0.0, sigma_m);
    const double side = 150.0 * std::sqrt(static_cast<double>(n) / 5000.0);
    std::vector<double> xy;
    xy.reserve(2 * n);
    const size_t n_clutter = n / 100;
    while (xy.size() / 2 < n - n_clutter) {
        const double ox = u(rng) * side, oy = u(rng) * side, h = u(rng) * 6.283185307179586;
        const double dx = std::cos(h), dy = std::sin(h);
        for (double off : {-5.25, -1.75, 1.75, 5.25}) {
            const bool dashed = std::fabs(off) < 3.0;
            const double phase = u(rng) * 9.0;
            for (double s = 0.0; s < 100.0 && xy.size() / 2 < n - n_clutter; s += 0.1) {
                if (dashed && std::fmod(s + phase, 9.0) >= 3.0) continue;
                xy.push_back(ox + s * dx - off * dy + jitter(rng));
                xy.push_back(oy + s * dy + off * dx + jitter(rng));
            }
        }
    }
    while (xy.size() / 2 < n) {
        xy.push_back(u(rng) * side);
        xy.push_back(u(rng) * side);
    }
    std::vector<size_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<double> out(2 * n);
    for (size_t i = 0; i < n; ++i) {
        out[2 * i] = xy[2 * order[i]];
        out[2 * i + 1] = xy[2 * order[i] + 1];
    }
    return out;
}

using sio_test::TempDir;

inline bool file_exists(const std::string& p) { return std::filesystem::exists(p); }

template <class T>
std::vector<T> read_binary(const std::filesystem::path& p, size_t count, size_t offset_bytes = 0) {
    std::vector<T> v(count);
    std::ifstream f(p, std::ios::binary);
    f.seekg(static_cast<std::streamoff>(offset_bytes));
    f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(count * sizeof(T)));
    if (!f) v.clear();
    return v;
}

// Runs a shell command, returns its exit status and stdout.
inline int run_command(const std::string& cmd, std::string* out = nullptr) {
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    std::string s;
    while (size_t k = fread(buf, 1, sizeof buf, p)) s.append(buf, k);
    const int rc = pclose(p);
    if (out) *out = s;
    return rc;
}

// True when /usr/bin/python3 can import the given module.
inline bool python_has(const std::string& module) {
    return file_exists("/usr/bin/python3") &&
           run_command("/usr/bin/python3 -c 'import " + module + "' >/dev/null 2>&1") == 0;
}

}  // namespace mapper_test
