// A plan's scripts (tools/pipeline/plan.h): the Slurm array, its resources and throttle, the retry count, the
// Kubernetes Indexed Job, the run's arguments quoted for the shell. The scripts run for real in
// tests/tools/cli_plan_test.sh (here) and cli_slurm_test.sh (a one-node Slurm cluster).
#include "tools/pipeline/plan.h"

#include "tools/pipeline/files.h"

#include <gtest/gtest.h>

namespace {

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

pipeline::PlanOptions options() {
    pipeline::PlanOptions o;
    o.shards = 12;
    o.dir = "/data/plans/town";
    o.sio_mapper = "/opt/sio/bin/sio-mapper";
    o.partition = "cpu";
    o.time_limit = "1:30:00";
    o.cpus_per_task = 4;
    o.gpus_per_task = 1;
    o.throttle = 5;
    o.retries = 3;
    return o;
}

TEST(Plan, SlurmArrayCarriesTheOptions) {
    const auto s = pipeline::plan_scripts(options(), {"--osm", "/data/a b.osm", "--oracle"});
    EXPECT_TRUE(has(s.array, "#SBATCH --array=1-12%5\n"));
    EXPECT_TRUE(has(s.array, "#SBATCH --requeue\n"));
    EXPECT_TRUE(has(s.array, "#SBATCH --partition=cpu\n#SBATCH --time=1:30:00\n#SBATCH --cpus-per-task=4\n"));
    EXPECT_TRUE(has(s.array, "#SBATCH --gpus-per-task=1\n"));
    EXPECT_TRUE(has(s.array, "#SBATCH --output=/data/plans/town/logs/shard-%a.log\n"));
    EXPECT_FALSE(has(s.merge_job, "gpus"));  // the merge runs on the CPU
    EXPECT_TRUE(has(s.shard, "retries=3\n"));
    EXPECT_TRUE(has(s.shard, "--osm '/data/a b.osm'"));
    EXPECT_TRUE(has(s.shard, "sio_mapper=${SIO_MAPPER:-/opt/sio/bin/sio-mapper}"));
    EXPECT_FALSE(has(s.shard, "@"));  // every field filled
    EXPECT_FALSE(has(s.array + s.merge + s.merge_job + s.local + s.kubernetes, "@N@"));
}

TEST(Plan, KubernetesIndexedJob) {
    const auto s = pipeline::plan_scripts(options(), {"--osm", "/data/in/roads.osm"});
    EXPECT_TRUE(has(s.kubernetes, "completionMode: Indexed\n"));
    EXPECT_TRUE(has(s.kubernetes, "completions: 12\n"));
    EXPECT_TRUE(has(s.kubernetes, "parallelism: 5\n"));
    EXPECT_TRUE(has(s.kubernetes, "backoffLimitPerIndex: 3\n"));
    EXPECT_TRUE(has(s.kubernetes, "mountPath: /data\n"));  // the deepest folder above the plan and the inputs
    EXPECT_TRUE(has(s.kubernetes, "nvidia.com/gpu: \"1\""));
    EXPECT_TRUE(has(s.shard, "JOB_COMPLETION_INDEX + 1"));
}

TEST(Plan, ShellQuoting) {
    EXPECT_EQ(pipeline::shell_quote("/a/b-c_1.osm"), "/a/b-c_1.osm");
    EXPECT_EQ(pipeline::shell_quote("a b"), "'a b'");
    EXPECT_EQ(pipeline::shell_quote("it's"), "'it'\\''s'");
    EXPECT_EQ(pipeline::shell_quote("$HOME"), "'$HOME'");
}

TEST(Plan, BadOptionsAreRefused) {
    auto o = options();
    EXPECT_NO_THROW(pipeline::check_plan_options(o));
    for (auto bad :
         {+[](pipeline::PlanOptions& p) { p.shards = 0; }, +[](pipeline::PlanOptions& p) { p.throttle = 13; },
          +[](pipeline::PlanOptions& p) { p.time_limit = "1h"; },
          +[](pipeline::PlanOptions& p) { p.partition = "a b"; }, +[](pipeline::PlanOptions& p) { p.retries = -1; },
          +[](pipeline::PlanOptions& p) { p.job_name = "Big"; }}) {
        auto p = options();
        bad(p);
        EXPECT_THROW(pipeline::check_plan_options(p), pipeline::InputError);
    }
}

TEST(Plan, RunArgumentsRepeatTheRun) {
    pipeline::RunConfig c;
    c.osm = "/data/in/roads.osm";
    c.oracle = true;
    c.ground_truth = "/data/in/map.geojson";
    c.stride_m = 0.1 + 0.2;  // not a short decimal: printed so that it reads back exactly
    c.mapper_settings = {"join_m=3"};
    c.lanelet_settings = {"recentre_max_m=8"};
    const auto a = pipeline::run_arguments(c);
    const std::vector<std::string> want = {
        "--osm",    "/data/in/roads.osm", "--ground-truth",      "/data/in/map.geojson",
        "--oracle", "--stride",           "0.30000000000000004", "--mapper",
        "join_m=3", "--lanelet",          "recentre_max_m=8",    "--shard-layout",
        "bisect"};
    EXPECT_EQ(a, want);
}

}  // namespace
