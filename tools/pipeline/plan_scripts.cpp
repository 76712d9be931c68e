// The texts of a plan's scripts (plan.h): templates with @NAME@ fields filled from the plan's options.
#include "plan.h"

#include <filesystem>
#include <map>
#include <string>

namespace pipeline {
namespace fs = std::filesystem;

namespace {

std::string filled(std::string text, const std::map<std::string, std::string>& fields) {
    for (const auto& [name, value] : fields) {
        std::string key = "@";
        key.append(name).append("@");
        for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
            text.replace(at, key.size(), value);
    }
    return text;
}

const char* const kShard = R"SH(#!/usr/bin/env bash
# One shard of the plan in @PLAN@, written by `sio-mapper plan` (docs/DESIGN.md "Shards on a cluster").
# The shard index 1..@N@ is the argument, else SLURM_ARRAY_TASK_ID, else JOB_COMPLETION_INDEX + 1 (Kubernetes).
# Idempotent and keyed by the index only: a finished shard (done/INDEX beside its road lanes) exits 0 at once, an
# unfinished one resumes its folder (finished batches are kept). On Slurm a failure other than bad usage or bad
# input (exit 2, 3: a retry would fail the same way) requeues the task (scontrol requeue) while
# SLURM_RESTART_COUNT < @RETRIES@; Slurm starts a requeued task again after its requeue delay (about 2 minutes).
set -u
plan=@PLAN@
n=@N@
retries=@RETRIES@
sio_mapper=${SIO_MAPPER:-@BIN@}
index=${1:-${SLURM_ARRAY_TASK_ID:-}}
if [[ -z $index && -n ${JOB_COMPLETION_INDEX:-} ]]; then index=$((JOB_COMPLETION_INDEX + 1)); fi
if ! [[ $index =~ ^[0-9]+$ ]] || ((index < 1 || index > n)); then
  echo "shard.sh: shard index '$index' is not 1..$n (the argument, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX)" >&2
  exit 2
fi
out=$plan/shards/$index
if [[ -e $plan/done/$index && -e $out/road_lanes.json ]]; then
  echo "shard $index/$n: finished already ($out)"
  exit 0
fi
restarts=${SLURM_RESTART_COUNT:-0}
echo "shard $index/$n: attempt $((restarts + 1)) on $(hostname) at $(date -u +%FT%TZ)"
"$sio_mapper"@GLOBAL@ run \
  @RUN_ARGS@ \
  --shard "$index/$n" --out "$out"
rc=$?
if ((rc == 0)); then
  : > "$plan/done/$index"
  echo "shard $index/$n: finished"
  exit 0
fi
echo "shard $index/$n: sio-mapper run exited $rc" >&2
if ((rc != 2 && rc != 3)) && [[ -n ${SLURM_JOB_ID:-} ]] && ((restarts < retries)); then
  echo "shard $index/$n: requeued (retry $((restarts + 1)) of $retries)" >&2
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$rc"
)SH";

const char* const kMerge = R"SH(#!/usr/bin/env bash
# The merge of the plan in @PLAN@ (sio-mapper plan): every shard folder that holds a run, merged into
# @PLAN@/merged. A shard that failed for good is named in sio-mapper merge's error: "shard(s) K/N missing" when
# it left no folder, "shard K/N has not finished" when it stopped midway. Exit code: sio-mapper merge's.
set -u
plan=@PLAN@
n=@N@
sio_mapper=${SIO_MAPPER:-@BIN@}
dirs=()
for ((k = 1; k <= n; k++)); do
  if [[ -e $plan/shards/$k/run.json ]]; then dirs+=("$plan/shards/$k"); fi
done
if ((${#dirs[@]} == 0)); then
  echo "merge: shard(s) 1..$n/$n missing: no shard of $plan ran; see $plan/logs" >&2
  exit 3
fi
"$sio_mapper"@GLOBAL@ merge "${dirs[@]}" --out "$plan/merged"
)SH";

const char* const kArray = R"SH(#!/usr/bin/env bash
#SBATCH --job-name=@JOB@-shards
#SBATCH --array=1-@N@@THROTTLE@
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=@PLAN@/logs/shard-%a.log
@SBATCH_RESOURCES@@SBATCH_GPUS@# The shard tasks of the plan in @PLAN@ (sio-mapper plan): array task K maps shard K of @N@; a failed task
# requeues itself (shard.sh). Submit with the merge: sio-mapper plan ... --submit, or
#   sbatch --parsable @PLAN@/array.sbatch  then  sbatch --dependency=afterany:<its id> @PLAN@/merge.sbatch
exec /bin/bash @PLAN@/shard.sh "$SLURM_ARRAY_TASK_ID"
)SH";

const char* const kMergeJob = R"SH(#!/usr/bin/env bash
#SBATCH --job-name=@JOB@-merge
#SBATCH --open-mode=append
#SBATCH --output=@PLAN@/logs/merge.log
@SBATCH_RESOURCES@# The merge job of the plan in @PLAN@: submitted with --dependency=afterany:<the array job>, so it also runs
# when a shard failed for good, and names that shard.
exec /bin/bash @PLAN@/merge.sh
)SH";

const char* const kLocal = R"SH(#!/usr/bin/env bash
# The plan in @PLAN@ on this machine, without a scheduler: every shard (shard.sh) with up to JOBS processes at
# once (default @JOBS@), a failed shard run again up to @RETRIES@ times (it resumes; not after bad usage or input,
# exit 2 or 3), then the merge. Logs in @PLAN@/logs. Exit code: the merge's.
# Usage: run-local.sh [JOBS]
set -u
plan=@PLAN@
n=@N@
retries=@RETRIES@
jobs=${1:-@JOBS@}
if ! [[ $jobs =~ ^[0-9]+$ ]] || ((jobs < 1)); then
  echo "run-local.sh: JOBS '$jobs' is not a positive number" >&2
  exit 2
fi
one() {
  local k=$1 attempt rc=0
  for ((attempt = 0; attempt <= retries; attempt++)); do
    bash "$plan/shard.sh" "$k" >> "$plan/logs/shard-$k.log" 2>&1
    rc=$?
    if ((rc == 0 || rc == 2 || rc == 3)); then break; fi
    echo "shard $k/$n: exit $rc; running it again (retry $((attempt + 1)) of $retries)" >> "$plan/logs/shard-$k.log"
  done
  echo "shard $k/$n: exit $rc (log: $plan/logs/shard-$k.log)"
  return "$rc"
}
running=0
for ((k = 1; k <= n; k++)); do
  one "$k" &
  running=$((running + 1))
  if ((running >= jobs)); then
    wait -n
    running=$((running - 1))
  fi
done
wait
bash "$plan/merge.sh" 2> >(tee -a "$plan/logs/merge.log" >&2) | tee -a "$plan/logs/merge.log"
exit "${PIPESTATUS[0]}"
)SH";

const char* const kKubernetes =
    R"SH(# The shards of the plan in @PLAN@ as a Kubernetes Indexed Job (written by sio-mapper plan; docs/DESIGN.md
# "Shards on a cluster"). Pod K (JOB_COMPLETION_INDEX = K - 1) runs shard.sh, which maps shard K of @N@.
# The PersistentVolumeClaim @CLAIM@ is mounted at @MOUNT@ and must hold the plan folder and the run's inputs at the
# paths this machine gave them; the image @IMAGE@ needs bash and sio-mapper on its PATH.
#   kubectl apply -f @PLAN@/kubernetes.yaml
#   kubectl wait --for=condition=complete --timeout=-1s job/@JOB@-shards   # or condition=failed
#   kubectl apply -f @PLAN@/kubernetes-merge.yaml                          # names the shards that failed
# A failed pod is retried for its index only (backoffLimitPerIndex, Kubernetes >= 1.29), finished indexes are
# kept; exit 2 or 3 (bad usage or input) fails the index at once, as a retry would fail the same way.
apiVersion: batch/v1
kind: Job
metadata:
  name: @JOB@-shards
spec:
  completionMode: Indexed
  completions: @N@
  parallelism: @PARALLELISM@
  backoffLimitPerIndex: @RETRIES@
  maxFailedIndexes: @N@
  podFailurePolicy:
    rules:
      - action: FailIndex
        onExitCodes:
          containerName: shard
          operator: In
          values: [2, 3]
@K8S_SHARD_POD@)SH";

const char* const kKubernetesMerge =
    R"SH(# The merge of the plan in @PLAN@ as a Kubernetes Job: apply it once job/@JOB@-shards has ended
# (kubernetes.yaml). It merges every shard that ran and names those that failed.
apiVersion: batch/v1
kind: Job
metadata:
  name: @JOB@-merge
spec:
  backoffLimit: 0
@K8S_MERGE_POD@)SH";

// The pod of either job: one container running a script of the plan, the volume that holds plan and inputs.
const char* const kKubernetesPod = R"SH(  template:
    spec:
      restartPolicy: Never
      containers:
        - name: @CONTAINER@
          image: @IMAGE@
          command: ["/bin/bash", "@PLAN@/@SCRIPT@"]
          env:
            - name: SIO_MAPPER
              value: sio-mapper
@RESOURCES@          volumeMounts:
            - name: data
              mountPath: @MOUNT@
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: @CLAIM@
)SH";

// The deepest folder above the plan and every absolute path among the run's arguments: where the volume that
// holds them all is mounted. The plan folder's parent when they share only the root.
std::string common_mount(const std::string& plan_dir, const std::vector<std::string>& run_args) {
    fs::path common = fs::path(plan_dir);
    for (const auto& a : run_args) {
        if (a.empty() || a[0] != '/') continue;
        const fs::path folder = fs::path(a).parent_path();
        fs::path mine;
        for (auto i = common.begin(), j = folder.begin(); i != common.end() && j != folder.end() && *i == *j; ++i, ++j)
            mine /= *i;
        common = mine;
    }
    if (common.empty() || common == "/") common = fs::path(plan_dir).parent_path();
    return common.string();
}

}  // namespace

PlanScripts plan_scripts(const PlanOptions& o, const std::vector<std::string>& run_args) {
    std::string args, global;
    for (size_t i = 0; i < run_args.size(); ++i) {
        // One option and its value a line, so that a reader sees the run's settings.
        const bool value_follows = i + 1 < run_args.size() && run_args[i + 1].rfind("--", 0) != 0;
        args.append(shell_quote(run_args[i]));
        if (value_follows) args.append(" ").append(shell_quote(run_args[++i]));
        if (i + 1 < run_args.size()) args.append(" \\\n  ");
    }
    for (const auto& g : o.global_args) global.append(" ").append(shell_quote(g));
    std::string sbatch_resources, sbatch_gpus, k8s_resources;
    if (!o.partition.empty()) sbatch_resources.append("#SBATCH --partition=").append(o.partition).append("\n");
    if (!o.time_limit.empty()) sbatch_resources.append("#SBATCH --time=").append(o.time_limit).append("\n");
    if (o.cpus_per_task > 0)
        sbatch_resources.append("#SBATCH --cpus-per-task=").append(std::to_string(o.cpus_per_task)).append("\n");
    if (o.gpus_per_task > 0)
        sbatch_gpus.append("#SBATCH --gpus-per-task=").append(std::to_string(o.gpus_per_task)).append("\n");
    if (o.cpus_per_task > 0 || o.gpus_per_task > 0) {
        k8s_resources = "          resources:\n";
        if (o.cpus_per_task > 0)
            k8s_resources.append("            requests:\n              cpu: \"")
                .append(std::to_string(o.cpus_per_task))
                .append("\"\n");
        if (o.gpus_per_task > 0)
            k8s_resources.append("            limits:\n              nvidia.com/gpu: \"")
                .append(std::to_string(o.gpus_per_task))
                .append("\"\n");
    }
    std::map<std::string, std::string> fields = {
        {"PLAN", o.dir},
        {"N", std::to_string(o.shards)},
        {"RETRIES", std::to_string(o.retries)},
        {"BIN", shell_quote(o.sio_mapper)},
        {"GLOBAL", global},
        {"RUN_ARGS", args},
        {"JOB", o.job_name},
        {"THROTTLE", o.throttle > 0 ? std::string("%").append(std::to_string(o.throttle)) : std::string()},
        {"SBATCH_RESOURCES", sbatch_resources},
        {"SBATCH_GPUS", sbatch_gpus},
        {"JOBS", std::to_string(o.local_jobs)},
        {"CLAIM", o.k8s_claim},
        {"IMAGE", o.k8s_image},
        {"MOUNT", common_mount(o.dir, run_args)},
        {"PARALLELISM", std::to_string(o.throttle > 0 ? o.throttle : o.shards)},
    };
    // Filled first and whole: the outer fill below sees no placeholder inside them.
    const auto pod = [&](const char* container, const char* script, const std::string& resources) {
        auto f = fields;
        f.insert({{"CONTAINER", container}, {"SCRIPT", script}, {"RESOURCES", resources}});
        return filled(kKubernetesPod, f);
    };
    fields["K8S_SHARD_POD"] = pod("shard", "shard.sh", k8s_resources);
    fields["K8S_MERGE_POD"] = pod("merge", "merge.sh", "");
    return {filled(kShard, fields),          filled(kMerge, fields), filled(kArray, fields),
            filled(kMergeJob, fields),       filled(kLocal, fields), filled(kKubernetes, fields),
            filled(kKubernetesMerge, fields)};
}

}  // namespace pipeline
