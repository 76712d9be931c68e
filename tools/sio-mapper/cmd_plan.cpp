// sio-mapper plan: a region cut into N shards and the scripts that run them on Slurm, on one machine or on
// Kubernetes (tools/pipeline/plan.h); --submit hands the plan to sbatch.
#include "commands.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/plan.h"
#include "tools/pipeline/stages.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include <unistd.h>

namespace sio_cli {
namespace {

// The path of this executable: what the jobs run unless --sio-mapper names another (the nodes must see it).
std::string own_executable() {
    char buf[4096];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    return n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string("sio-mapper");
}

int plan(const RunConfig& c, const std::vector<double>& bbox, const std::string& layout, PlanOptions o, bool submit,
         const Global& global) {
    const RunConfig cfg = checked_run_config(c, bbox, "", layout);
    check_plan_options(o);
    o.sio_mapper = o.sio_mapper.empty() ? own_executable() : std::filesystem::absolute(o.sio_mapper).string();
    if (!global.device.empty()) o.global_args = {"--device", global.device};
    if (global.validation) o.global_args.emplace_back("--validation");
    // The region is read as a run reads it, so a bad input or an empty shard is refused here, not on the cluster.
    auto imagery = open_run_imagery(cfg);
    const Region region = prepare_region(cfg, imagery.get());
    const std::vector<ShardSummary> shards = summarize_shards(region, o.shards, cfg.shard.layout);
    write_plan(cfg, o, shards);
    const std::string dir = std::filesystem::weakly_canonical(std::filesystem::absolute(o.dir)).string();
    std::printf("plan: %zu roads, %zu tiles in %d shards (layout %s)\n", region.net.roads.size(), region.tiles.size(),
                o.shards, shard_layout_name(cfg.shard.layout));
    for (size_t k = 0; k < shards.size(); ++k)
        std::printf("  shard %zu: %zu roads, %.2f km, %zu tiles, %.0f x %.0f m (aspect %.2f)\n", k + 1, shards[k].roads,
                    shards[k].road_length_m / 1000.0, shards[k].tiles, shards[k].max_x_m - shards[k].min_x_m,
                    shards[k].max_y_m - shards[k].min_y_m, shards[k].aspect());
    if (submit) {
        const SubmittedJobs jobs = submit_plan(dir);
        std::printf("submitted: array job %s (%d tasks), merge job %s (after the array)\n", jobs.array_job.c_str(),
                    o.shards, jobs.merge_job.c_str());
        std::printf("map: %s/merged/map.geojson once job %s has finished; logs in %s/logs\n", dir.c_str(),
                    jobs.merge_job.c_str(), dir.c_str());
    } else {
        std::printf(
            "slurm: sio-mapper plan ... --submit, or sbatch %s/array.sbatch, then %s/merge.sbatch with "
            "--dependency=afterany:<the array job>\n",
            dir.c_str(), dir.c_str());
        std::printf("here: %s/run-local.sh [JOBS]; kubernetes: %s/kubernetes.yaml\n", dir.c_str(), dir.c_str());
    }
    return kOk;
}

}  // namespace

Runner add_plan(CLI::App& app, const Global& global) {
    auto cfg = std::make_shared<RunConfig>();
    auto bbox = std::make_shared<std::vector<double>>();
    auto layout = std::make_shared<std::string>("bisect");
    auto o = std::make_shared<PlanOptions>();
    auto submit = std::make_shared<bool>(false);
    add_run_options(app, *cfg, *bbox, *layout);
    app.add_option("--shards", o->shards, "N: how many shards (1 .. 4096)")->required();
    app.add_option("--out", o->dir, "The plan folder: scripts, the shards' run folders, logs, the merged map")
        ->required();
    app.add_option("--partition", o->partition, "Slurm partition (default: the cluster's)");
    app.add_option("--time", o->time_limit, "Slurm time limit of one task: minutes or [D-]HH:MM[:SS]");
    app.add_option("--cpus-per-task", o->cpus_per_task, "CPUs of one task (Slurm, Kubernetes requests)");
    app.add_option("--gpus-per-task", o->gpus_per_task,
                   "GPUs of one task (Slurm --gpus-per-task, Kubernetes nvidia.com/gpu)");
    app.add_option("--throttle", o->throttle, "At most K tasks at once (Slurm --array=1-N%K, Kubernetes parallelism)");
    app.add_option(
        "--retries", o->retries,
        "Retries of a failed shard: Slurm requeues, local re-runs, Kubernetes backoffLimitPerIndex (default 2)");
    app.add_option("--job-name", o->job_name, "Name of the jobs: NAME-shards, NAME-merge (default sio-mapper)");
    app.add_option("--local-jobs", o->local_jobs, "Default processes of run-local.sh (default 2)");
    app.add_option("--sio-mapper", o->sio_mapper,
                   "The sio-mapper the jobs run (default: this one; every node must see it)");
    app.add_option("--k8s-image", o->k8s_image, "Container image of the Kubernetes jobs (default sio-mapper:latest)");
    app.add_option("--k8s-claim", o->k8s_claim,
                   "PersistentVolumeClaim holding the inputs and the plan (default sio-data)");
    app.add_flag("--submit", *submit, "Submit the plan with sbatch: the array, then the merge depending on it");
    app.footer(
        "Writes shard.sh (one shard by index: idempotent, resuming, requeued on failure), array.sbatch, merge.sbatch,\n"
        "run-local.sh (no scheduler), kubernetes.yaml (an Indexed Job) and plan.json; docs/DESIGN.md \"Shards on a "
        "cluster\".");
    return [cfg, bbox, layout, o, submit, &global] { return plan(*cfg, *bbox, *layout, *o, *submit, global); };
}

}  // namespace sio_cli
