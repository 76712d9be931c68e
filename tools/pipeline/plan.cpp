#include "plan.h"

#include "files.h"
#include "run_folder.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <regex>
#include <stdexcept>

#include <sys/stat.h>
#include <sys/wait.h>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string number(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string absolute_path(const std::string& p) { return fs::weakly_canonical(fs::absolute(p)).string(); }

std::string joined(const std::vector<std::string>& parts) {
    std::string s;
    for (const auto& p : parts) s.append(s.empty() ? "" : ",").append(p);
    return s;
}

// Runs a command with its output read back; the exit status in status.
std::string command_output(const std::string& command, int& status) {
    std::string out;
    FILE* p = ::popen(command.c_str(), "r");
    if (!p) throw std::runtime_error("cannot start: " + command);
    char buf[4096];
    size_t got = 0;
    while ((got = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, got);
    const int raw = ::pclose(p);
    status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

// The job id of `sbatch --parsable` ("123" or "123;cluster"); runtime_error with sbatch's message otherwise.
std::string sbatch(const std::string& args) {
    int status = 0;
    std::string out = command_output("sbatch --parsable " + args + " 2>&1", status);
    if (status != 0 || out.empty() ||
        out.find_first_not_of("0123456789;_abcdefghijklmnopqrstuvwxyz-") != std::string::npos) {
        const size_t nl = out.rfind('\n');
        std::string msg = "sbatch failed (exit ";
        msg.append(std::to_string(status)).append("): ").append(nl == std::string::npos ? out : out.substr(nl + 1));
        throw std::runtime_error(msg);
    }
    return out.substr(0, out.find(';'));
}

void write_script(const fs::path& path, const std::string& text) {
    write_file_atomic(path, text);
    ::chmod(path.c_str(), 0755);
}

}  // namespace

std::string shell_quote(const std::string& word) {
    static const std::regex plain("[A-Za-z0-9_./:=,+%@-]+");
    if (std::regex_match(word, plain)) return word;
    std::string q = "'";
    for (const char ch : word) q.append(ch == '\'' ? "'\\''" : std::string(1, ch));
    return q.append("'");
}

void check_plan_options(const PlanOptions& o) {
    if (o.shards < 1 || o.shards > 4096)
        throw InputError("--shards " + std::to_string(o.shards) + ": expected 1 .. 4096");
    if (o.dir.empty()) throw InputError("plan: no plan folder given (--out)");
    static const std::regex partition("[A-Za-z0-9_.-]+"), time_limit("([0-9]+-)?[0-9]+(:[0-9]+){0,2}");
    if (!o.partition.empty() && !std::regex_match(o.partition, partition))
        throw InputError("--partition " + o.partition + ": expected a Slurm partition name (letters, digits, _ . -)");
    if (!o.time_limit.empty() && !std::regex_match(o.time_limit, time_limit))
        throw InputError("--time " + o.time_limit + ": expected minutes or [D-]HH:MM[:SS] (e.g. 90, 1:30:00, 2-00)");
    if (o.cpus_per_task < 0 || o.cpus_per_task > 4096)
        throw InputError("--cpus-per-task " + std::to_string(o.cpus_per_task) +
                         ": expected 1 .. 4096 (0: the cluster's default)");
    if (o.gpus_per_task < 0 || o.gpus_per_task > 64)
        throw InputError("--gpus-per-task " + std::to_string(o.gpus_per_task) + ": expected 0 .. 64");
    if (o.throttle < 0 || o.throttle > o.shards)
        throw InputError("--throttle " + std::to_string(o.throttle) + ": expected 1 .. --shards (0: no limit)");
    if (o.retries < 0 || o.retries > 100)
        throw InputError("--retries " + std::to_string(o.retries) + ": expected 0 .. 100");
    if (o.local_jobs < 1 || o.local_jobs > 4096)
        throw InputError("--local-jobs " + std::to_string(o.local_jobs) + ": expected 1 .. 4096");
    static const std::regex job_name("[a-z0-9]([-a-z0-9]{0,40}[a-z0-9])?");
    if (!std::regex_match(o.job_name, job_name))
        throw InputError("--job-name " + o.job_name +
                         ": expected lower-case letters, digits and - (a Kubernetes name), at most 42");
    static const std::regex k8s_claim_name("[a-z0-9]([-a-z0-9.]*[a-z0-9])?");
    if (!std::regex_match(o.k8s_claim, k8s_claim_name))
        throw InputError("--k8s-claim " + o.k8s_claim +
                         ": expected a Kubernetes name (lower-case letters, digits, - .)");
    if (o.k8s_image.empty() || o.k8s_image.find_first_of(" \t\n\"'") != std::string::npos)
        throw InputError("--k8s-image " + o.k8s_image + ": expected an image reference without spaces or quotes");
}

std::vector<std::string> run_arguments(const RunConfig& c) {
    const RunConfig d;  // the defaults: only what differs is written, so the job line stays readable
    std::vector<std::string> a;
    const auto add = [&](const char* opt, const std::string& v) {
        a.emplace_back(opt);
        a.push_back(v);
    };
    add("--osm", absolute_path(c.osm));
    if (!c.imagery.empty()) add("--imagery", absolute_path(c.imagery));
    if (c.imagery_crs != d.imagery_crs) add("--imagery-crs", c.imagery_crs);
    if (c.aerial_lanes) a.emplace_back("--aerial-lanes");
    if (c.bbox) {
        std::vector<std::string> b;
        for (double v : *c.bbox) b.push_back(number(v, 17));
        add("--bbox", joined(b));
    }
    if (!c.highway_classes.empty()) add("--highways", joined(c.highway_classes));
    if (!c.weights.empty()) add("--weights", absolute_path(c.weights));
    if (!c.ground_truth.empty()) add("--ground-truth", absolute_path(c.ground_truth));
    if (c.oracle) a.emplace_back("--oracle");
    if (c.batch != d.batch) add("--batch", std::to_string(c.batch));
    if (c.fp16_weights) a.emplace_back("--fp16-weights");
    if (c.stride_m != d.stride_m) add("--stride", number(c.stride_m, 17));
    if (c.north_up) a.emplace_back("--north-up");
    if (c.threshold != d.threshold) add("--threshold", number(c.threshold, 9));
    for (const auto& s : c.mapper_settings) add("--mapper", s);
    if (c.left_hand_traffic) a.emplace_back("--left-hand-traffic");
    for (const auto& s : c.lanelet_settings) add("--lanelet", s);
    add("--shard-layout", shard_layout_name(c.shard.layout));
    return a;
}

double ShardSummary::aspect() const {
    const double w = std::max(max_x_m - min_x_m, 1e-9), h = std::max(max_y_m - min_y_m, 1e-9);
    return std::max(w, h) / std::min(w, h);
}

std::vector<ShardSummary> summarize_shards(const Region& region, int count, ShardLayout layout) {
    const std::vector<int> shard = shard_of_roads(region.net, count, layout);
    std::vector<ShardSummary> out(count);
    for (auto& s : out) s.min_x_m = s.min_y_m = 1e300, s.max_x_m = s.max_y_m = -1e300;
    for (size_t r = 0; r < region.net.roads.size(); ++r) {
        ShardSummary& s = out[shard[r]];
        ++s.roads;
        s.road_length_m += region.net.roads[r].length_m;
        for (const auto& p : region.net.roads[r].points_local) {
            s.min_x_m = std::min(s.min_x_m, p.x()), s.max_x_m = std::max(s.max_x_m, p.x());
            s.min_y_m = std::min(s.min_y_m, p.y()), s.max_y_m = std::max(s.max_y_m, p.y());
        }
    }
    for (const auto& t : region.tiles) ++out[shard[t.road]].tiles;
    for (int k = 0; k < count; ++k)
        if (out[k].tiles == 0)
            throw InputError("--shards " + std::to_string(count) + ": shard " + std::to_string(k + 1) +
                             " would hold no roads (" + std::to_string(region.net.roads.size()) +
                             " roads in the region); use fewer shards");
    return out;
}

void write_plan(const RunConfig& c, const PlanOptions& o, const std::vector<ShardSummary>& shards) {
    const fs::path dir = absolute_path(o.dir);
    // The scripts' #SBATCH lines and Kubernetes paths take no quoting: a folder with spaces would be cut apart.
    if (dir.string().find_first_of(" \t\n'\"\\$`") != std::string::npos)
        throw InputError("--out " + o.dir + ": the plan folder's path must not hold spaces, quotes, $ or backslashes");
    const std::vector<std::string> args = run_arguments(c);
    json plan = {
        {"tool", "sio-mapper plan"},  {"shards", o.shards},    {"shard_layout", shard_layout_name(c.shard.layout)},
        {"sio_mapper", o.sio_mapper}, {"run_arguments", args}, {"global_arguments", o.global_args}};
    const fs::path plan_path = dir / "plan.json";
    if (fs::exists(plan_path)) {
        json old;
        try {
            old = json::parse(read_file(plan_path));
        } catch (const json::exception&) {
            throw InputError(plan_path.string() + ": unreadable plan; use an empty folder");
        }
        for (const char* key : {"shards", "shard_layout", "run_arguments", "global_arguments"})
            if (old.value(key, json()) != plan[key])
                throw InputError(dir.string() + ": holds the plan of another run (" + key +
                                 " differs); use another --out folder");
    }
    json list = json::array();
    for (size_t k = 0; k < shards.size(); ++k) {
        const ShardSummary& s = shards[k];
        list.push_back({{"shard", k + 1},
                        {"roads", s.roads},
                        {"tiles", s.tiles},
                        {"road_length_m", s.road_length_m},
                        {"extent_local_m", {s.min_x_m, s.min_y_m, s.max_x_m, s.max_y_m}},
                        {"aspect", s.aspect()}});
    }
    plan["shard_list"] = list;
    for (const char* sub : {"", "shards", "done", "logs"}) ensure_writable_dir(dir / sub);
    PlanOptions abs = o;
    abs.dir = dir.string();
    const PlanScripts s = plan_scripts(abs, args);
    write_script(dir / "shard.sh", s.shard);
    write_script(dir / "merge.sh", s.merge);
    write_script(dir / "array.sbatch", s.array);
    write_script(dir / "merge.sbatch", s.merge_job);
    write_script(dir / "run-local.sh", s.local);
    write_file_atomic(dir / "kubernetes.yaml", s.kubernetes);
    write_file_atomic(dir / "kubernetes-merge.yaml", s.kubernetes_merge);
    write_file_atomic(plan_path, plan.dump(2));
}

SubmittedJobs submit_plan(const std::string& plan_dir) {
    const fs::path dir = absolute_path(plan_dir);
    SubmittedJobs jobs;
    jobs.array_job = sbatch(shell_quote((dir / "array.sbatch").string()));
    // afterany, not afterok: the merge also runs when a shard failed for good, and its error names that shard.
    std::string dep = "--dependency=afterany:";
    dep.append(jobs.array_job).append(" ").append(shell_quote((dir / "merge.sbatch").string()));
    jobs.merge_job = sbatch(dep);
    write_file_atomic(dir / "jobs.json", json({{"array_job", jobs.array_job}, {"merge_job", jobs.merge_job}}).dump(2));
    return jobs;
}

}  // namespace pipeline
