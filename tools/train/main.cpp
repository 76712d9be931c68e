// sio-train: trains SIO-Net with LibTorch and exports engine weights (docs/design/training.md).
// Subcommands: train, export, forward, eval, synth, bench. Exit codes: 0 ok (also when a --max-minutes or
// --max-steps budget stopped a run after its checkpoint), 1 failure, 2 bad usage, 3 bad input,
// 130 interrupted (after the checkpoint).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "engine/model/error.h"
#include "tools/train/commands.h"
#include "tools/train/error.h"

int main(int argc, char** argv) {
    // libgomp reads OMP_WAIT_POLICY when it loads, before main: on this shared 2-core machine spinning
    // OpenMP threads make every op wait for a scheduler tick (measured 3-6x slower under load), so restart
    // once with PASSIVE unless the caller chose a policy.
    // glibc reads its MALLOC_* tunables at start-up too: keep freed memory (no mmap, no trimming), since
    // fresh pages cost ~3.7 ms per MB here and every step frees and reallocates the same ~GB (mallopt can
    // only set a trim threshold below 2 GB, less than a step's peak).
    if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
        setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
        setenv("MALLOC_MMAP_MAX_", "0", 0);
        setenv("MALLOC_TRIM_THRESHOLD_", "100000000000", 0);
        execv("/proc/self/exe", argv);  // returns only on failure: then run with the default policy
    }
    using namespace sio_train;
    CLI::App app{"sio-train: train SIO-Net with LibTorch, export engine weights"};
    app.require_subcommand(1);
    int64_t threads = 0;
    app.add_option("--threads", threads, "LibTorch intra-op threads (0: all cores)");
    std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
    add_train_command(app, commands);
    add_export_command(app, commands);
    add_average_command(app, commands);
    add_forward_command(app, commands);
    add_eval_command(app, commands);
    add_show_command(app, commands);
    add_synth_command(app, commands);
    add_bench_command(app, commands);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    try {
        tune_runtime(threads);
        for (auto& [sub, run] : commands)
            if (sub->parsed()) return run();
    } catch (const sio_train::Error& e) {
        std::fprintf(stderr, "sio-train: %s\n", e.what());
        return 3;
    } catch (const engine::model::Error& e) {
        std::fprintf(stderr, "sio-train: %s\n", e.what());
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sio-train: %s\n", e.what());
        return 1;
    }
    return 2;
}
