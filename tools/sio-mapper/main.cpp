// sio-mapper: lane-level HD maps from satellite imagery and OpenStreetMap.
#include "commands.h"

#include <cstdio>
#include <map>

int main(int argc, char** argv) {
    using namespace sio_cli;
    CLI::App app{"sio-mapper: lane-level HD maps from satellite imagery and OpenStreetMap (SIO-Mapper)"};
    app.require_subcommand(1);
    app.set_config("--config", "", "Read options from a TOML/INI file (keys are the long option names)");
    app.footer(
        "Exit codes: 0 ok; 1 an internal or unexpected error (\"internal error: ...\" is a bug: please report it);\n"
        "2 bad usage; 3 bad input (a missing, unreadable or wrong input, an unwritable output folder, or one in use "
        "by\n"
        "another run); 4 no usable Vulkan device (no driver, no such device, or one without Vulkan 1.2 compute);\n"
        "130 interrupted (finished batches are kept: the same command resumes).\n"
        "Environment: SIO_VK_DEVICE (device index or name), SIO_VK_VALIDATION=1, SIO_VK_PIPELINE_CACHE (path), "
        "GDAL_CACHEMAX (MB of GeoTIFF blocks kept decoded; default 256).");
    Global global;
    app.add_option("--device", global.device, "Vulkan device: an index from `sio-mapper devices` or a name substring");
    app.add_flag("--validation", global.validation, "Enable the Vulkan validation layer");

    std::map<CLI::App*, Runner> runners;
    {
        CLI::App* sub =
            app.add_subcommand("bench", "Tiles/s of SIO-Net on the current device, printed and saved as JSON");
        runners[sub] = add_bench(*sub, global);
    }
    {
        CLI::App* sub =
            app.add_subcommand("debug", "A picture of a region's inputs: imagery, roads, tile footprints, road mask");
        runners[sub] = add_debug(*sub, global);
    }
    {
        CLI::App* sub = app.add_subcommand("devices", "List Vulkan devices, the one chosen, and its limits");
        runners[sub] = add_devices(*sub, global);
    }
    {
        CLI::App* sub = app.add_subcommand(
            "demo", "The embedded default: a procedural town rendered, mapped end to end and scored");
        runners[sub] = add_demo(*sub, global);
    }
    {
        CLI::App* sub =
            app.add_subcommand("run", "OSM + imagery -> a georeferenced lane map (GeoJSON, Lanelet2) and a report");
        runners[sub] = add_run(*sub, global);
    }
    {
        CLI::App* sub = app.add_subcommand(
            "merge", "Merge the shard folders of a region (run --shard K/N) into one map and report");
        runners[sub] = add_merge(*sub, global);
    }
    {
        CLI::App* sub = app.add_subcommand("plan",
                                           "Cut a region into N shards and write (or --submit) the Slurm, local and "
                                           "Kubernetes jobs that map and merge them");
        runners[sub] = add_plan(*sub, global);
    }
    {
        CLI::App* sub = app.add_subcommand(
            "eval", "A map against a ground truth: C_m, A_m(theta), D_v, Chamfer P/R/F1, type accuracy");
        runners[sub] = add_eval(*sub, global);
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? kOk : kUsage;
    }
    try {
        for (auto& [sub, run] : runners)
            if (sub->parsed()) return run();
    } catch (...) {
        const Failure f = failure_of(std::current_exception());
        std::fprintf(stderr, "sio-mapper: %s\n", f.message.c_str());
        return f.code;
    }
    return kUsage;
}
