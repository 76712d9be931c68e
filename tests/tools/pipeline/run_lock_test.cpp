#include "tools/pipeline/files.h"
#include "tools/pipeline/run_folder.h"

#include "temp_dir.h"

#include <gtest/gtest.h>

#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {
using namespace pipeline;
using pipeline_test::TempDir;

std::string hostname() {
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    return host;
}

TEST(RunLock, ASecondHolderIsRefusedWithTheHolderNamed) {
    TempDir tmp;
    RunLock first(tmp.path());
    // flock(2) locks belong to an open file, so a second open in the same process conflicts like another process.
    try {
        RunLock second(tmp.path());
        FAIL() << "the second lock was granted";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(tmp.path().string() + ": another sio-mapper run is using this folder"), std::string::npos)
            << what;
        EXPECT_NE(what.find("pid " + std::to_string(::getpid()) + " on " + hostname()), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    }
}

TEST(RunLock, IsFreeOnceItsHolderIsGoneHoweverItWent) {
    TempDir tmp;
    { RunLock held(tmp.path()); }
    EXPECT_NO_THROW(RunLock again(tmp.path())) << "released by its destructor";
    // A holder that dies without cleaning up (here _exit in a child: no destructors) leaves its file, not its lock.
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        RunLock* leaked = new RunLock(tmp.path());
        (void)leaked;
        ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_TRUE(std::filesystem::exists(tmp.path() / "run.lock"));
    EXPECT_NO_THROW(RunLock after_death(tmp.path()));
    // A lock file naming some other, long gone, holder locks nothing either.
    tmp.write("run.lock", "pid 999999 on elsewhere\n");
    EXPECT_NO_THROW(RunLock stale(tmp.path()));
}

TEST(RunLock, MovesKeepOneHolder) {
    TempDir tmp;
    RunLock a(tmp.path());
    RunLock b(std::move(a));
    EXPECT_THROW(RunLock c(tmp.path()), InputError);
    b = RunLock();
    EXPECT_NO_THROW(RunLock d(tmp.path()));
}

}  // namespace
