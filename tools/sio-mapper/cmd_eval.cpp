#include "commands.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/inputs.h"
#include "host/eval/report.h"

#include <cstdio>

namespace sio_cli {
namespace {

struct EvalArgs {
    std::string map, ground_truth, json_out;
    double edge_m = 5.0, gate_m = 2.0;
    bool class_aware = false;
    std::string aerial_edges = "solid";
};

int run_eval(const EvalArgs& a) {
    // The constructed map is read first; the ground truth is expressed in the constructed map's frame.
    const host::hdmap::Map m = read_any_map(a.map, std::nullopt);
    const host::hdmap::Map gt = read_any_map(a.ground_truth, m.crs.origin, a.aerial_edges == "solid");
    host::eval::EvalOptions o;
    o.edge_length_m = a.edge_m;
    o.gate_m = a.gate_m;
    o.class_aware = a.class_aware;
    try {
        host::eval::validate(o);
    } catch (const std::exception& e) { throw InputError(e.what()); }
    const auto report = host::eval::evaluate_maps(m, gt, o);
    std::printf("%s", host::eval::to_markdown(report).c_str());
    if (!a.json_out.empty()) write_file_atomic(a.json_out, host::eval::to_json(report).dump(2) + "\n");
    return kOk;
}

}  // namespace

Runner add_eval(CLI::App& app, const Global&) {
    auto a = std::make_shared<EvalArgs>();
    app.add_option("map", a->map, "The constructed map (GeoJSON, Lanelet2 .osm, ...)")->required();
    app.add_option("ground_truth", a->ground_truth, "The ground truth (any supported HD map format)")->required();
    app.add_option("--json", a->json_out, "Also write the metrics as JSON here");
    app.add_option("--edge-length", a->edge_m, "Edge length for C_m / A_m / D_v, metres")->check(CLI::PositiveNumber);
    app.add_option("--gate", a->gate_m, "Pairs farther than this never match, metres")->check(CLI::PositiveNumber);
    app.add_flag("--class-aware", a->class_aware, "Only lines of the same class may match");
    app.add_option(
           "--aerial-outer-edges", a->aerial_edges,
           "An aerial-lanes ground truth's derived outer lane edges: solid (white solid lines) or none (left out)")
        ->check(CLI::IsMember({"solid", "none"}));
    return [a] { return run_eval(*a); };
}

}  // namespace sio_cli
