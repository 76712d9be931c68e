#pragma once
// A per-process scratch folder for the OSM / GeoJSON reader tests, removed at exit.
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace osm_test {

class TempDir {
public:
    explicit TempDir(const std::string& prefix)
        : path_(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
        std::filesystem::create_directories(path_);
    }
    ~TempDir() { std::filesystem::remove_all(path_); }
    std::string write(const std::string& name, const std::string& bytes) const {
        const std::filesystem::path p = path_ / name;
        std::ofstream(p, std::ios::binary) << bytes;
        return p.string();
    }

private:
    std::filesystem::path path_;
};

}  // namespace osm_test
