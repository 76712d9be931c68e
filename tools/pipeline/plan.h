#pragma once
// A region cut into shards and the scripts that run them (`sio-mapper plan`): on Slurm (a job array and a merge
// job that depends on it), on one machine (several processes, then the merge) or on Kubernetes (an Indexed Job).
// Every runner calls the same shard script with an index 1..N, so a plan runs unchanged on each; see
// docs/DESIGN.md "Shards on a cluster".
//
// The plan folder:
//   plan.json           the run's arguments, the shard count and layout, and each shard's roads, tiles and extent
//   shard.sh [INDEX]    one shard: `sio-mapper run ... --shard INDEX/N --out PLAN/shards/INDEX`; idempotent (a
//                       finished shard exits at once), resuming (an unfinished one keeps its batches), requeued on
//                       Slurm after a failure that is not bad input, up to --retries times (SLURM_RESTART_COUNT)
//   merge.sh            `sio-mapper merge` over the shard folders that exist: a shard that failed for good is
//                       named in its error ("shard(s) K/N missing")
//   array.sbatch        the Slurm job array (--array=1-N[%K], --requeue) running shard.sh
//   merge.sbatch        the Slurm merge job (submitted with --dependency=afterany:<array job>)
//   run-local.sh [JOBS] every shard with up to JOBS processes on this machine, retried, then the merge
//   kubernetes.yaml     a Kubernetes Indexed Job (JOB_COMPLETION_INDEX + 1 is the shard)
//   kubernetes-merge.yaml  the merge as a Kubernetes Job, applied once the Indexed Job has ended
//   shards/K/           shard K's run folder; done/K: the marker of a finished shard; logs/: every job's log
#include "config.h"
#include "stages.h"

#include <string>
#include <vector>

namespace pipeline {

struct PlanOptions {
    int shards = 0;                        // N: 1 .. 4096
    std::string dir;                       // the plan folder
    std::string sio_mapper;                // the binary the jobs run (an absolute path seen by every node)
    std::vector<std::string> global_args;  // sio-mapper's own options before the command (--device, --validation)
    std::string job_name = "sio-mapper";   // Slurm job names NAME-shards, NAME-merge; Kubernetes Job names too
    std::string partition;                 // Slurm partition ("": the cluster's default)
    std::string time_limit;                // Slurm time limit per task: minutes, [D-]HH:MM[:SS] ("": the partition's)
    int cpus_per_task = 0;                 // 0: the cluster's default
    int gpus_per_task = 0;
    int throttle = 0;    // at most this many array tasks at once (%K); 0: no limit
    int retries = 2;     // requeues of a failed task (Slurm) or attempts after the first (local runner)
    int local_jobs = 2;  // run-local.sh's default number of processes
    std::string k8s_image = "sio-mapper:latest";  // the container image with sio-mapper on its PATH
    std::string k8s_claim = "sio-data";           // the PersistentVolumeClaim holding the inputs and the plan
};

// InputError (one line, naming the option) for a value a scheduler would refuse or misread.
void check_plan_options(const PlanOptions& options);

// The `sio-mapper run` arguments that repeat this run on another machine: absolute paths, every setting that
// differs from the default, numbers printed so that they read back exactly. Without --shard and --out.
std::vector<std::string> run_arguments(const RunConfig& config);

struct ShardSummary {
    size_t roads = 0, tiles = 0;
    double road_length_m = 0;
    double min_x_m = 0, min_y_m = 0, max_x_m = 0, max_y_m = 0;  // the extent of its roads in the local frame
    double aspect() const;                                      // the extent's longer side over its shorter (1: square)
};

// The shards of a region as `run --shard K/N` with config's layout will cut them. InputError when a shard
// would hold no roads.
std::vector<ShardSummary> summarize_shards(const Region& region, int count, ShardLayout layout);

// Writes the plan folder described above (InputError when it holds another run's plan).
void write_plan(const RunConfig& config, const PlanOptions& options, const std::vector<ShardSummary>& shards);

// The script texts (plan_scripts.cpp), from the plan's absolute folder and the run's arguments.
struct PlanScripts {
    std::string shard, merge, array, merge_job, local, kubernetes, kubernetes_merge;
};
PlanScripts plan_scripts(const PlanOptions& options, const std::vector<std::string>& run_args);

// Submits a written plan with sbatch (the array, then the merge depending on it); returns their job ids.
// std::runtime_error naming sbatch's message when a submission fails.
struct SubmittedJobs {
    std::string array_job, merge_job;
};
SubmittedJobs submit_plan(const std::string& plan_dir);

// A word for a POSIX shell: as it is when it is plain, single-quoted otherwise.
std::string shell_quote(const std::string& word);

}  // namespace pipeline
