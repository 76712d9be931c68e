#include "host/world/sources.h"

#include <filesystem>

#include "host/hdmap/io.h"
#include "host/world/rng.h"

namespace host::world {

namespace fs = std::filesystem;

hdmap::Map load_hd_map(const std::string& path) {
    const std::string ext = fs::path(path).extension().string();
    if (ext == ".osm") return hdmap::read_lanelet2(path);
    if (ext == ".xodr") return hdmap::read_opendrive(path);
    if (ext == ".txt") return hdmap::read_apollo(path);
    if (ext == ".geojson") return hdmap::read_geojson(path);
    if (ext == ".json")
        return hdmap::av2_city_from_filename(path) ? hdmap::read_argoverse2(path) : hdmap::read_geojson(path);
    throw Error(path + ": unknown HD map kind (expected .osm, .xodr, .txt, .json or .geojson)");
}

std::vector<NamedMap> named_maps(const std::string& name, const std::string& hdmaps_dir) {
    const fs::path dir(hdmaps_dir);
    std::vector<NamedMap> out;
    auto argo = [&](const std::string& city) {
        for (const auto& e : fs::directory_iterator(dir / "argoverse2")) {
            const std::string f = e.path().filename().string();
            if (e.path().extension() == ".json" && f.find("_" + city) != std::string::npos)
                out.push_back({"argoverse-" + city, e.path().string()});
        }
    };
    if (name == "karlsruhe")
        out.push_back({name, (dir / "lanelet2-karlsruhe/mapping_example.osm").string()});
    else if (name == "apollo")
        out.push_back({name, (dir / "apollo-borregas/base_map.txt").string()});
    else if (name == "opendrive")
        out.push_back({name, (dir / "opendrive-munich-mona/MONAEast.xodr").string()});
    else if (name == "argoverse" && fs::is_directory(dir / "argoverse2")) {
        argo("PIT");
        argo("ATX");
        argo("MIA");
    } else if (name.rfind("argoverse-", 0) == 0 && fs::is_directory(dir / "argoverse2"))
        argo(name.substr(10));
    else
        throw Error("unknown map name '" + name + "' (karlsruhe, argoverse, argoverse-PIT|ATX|MIA, apollo, opendrive)");
    if (out.empty()) throw Error("map '" + name + "': no file under " + hdmaps_dir);
    for (const NamedMap& m : out)
        if (!fs::exists(m.path)) throw Error("map '" + name + "': missing " + m.path);
    return out;
}

}  // namespace host::world
