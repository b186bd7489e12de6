// The server's store and job pool without HTTP: atomic files, the index rebuilt at start with
// stray temp files removed, single-flight jobs, bounded queue, failures.
#include "server_test_support.hpp"

#include <atomic>

#include "jobs.hpp"
#include "mograph/error.hpp"
#include "store.hpp"

using namespace mograph::server;
using namespace mograph::test;
namespace fs = std::filesystem;

TEST(ServerStore, WritesAreVisibleAndSurviveARestart) {
    TempDir tmp;
    {
        Store s(tmp.str());
        EXPECT_FALSE(s.has("graphs", "a.json"));
        s.write("graphs", "a.json", "{\"x\":1}");
        EXPECT_TRUE(s.has("graphs", "a.json"));
        EXPECT_EQ(*s.read("graphs", "a.json"), "{\"x\":1}");
    }
    // Killed writers leave "<file>.tmp.<pid>"; the next start deletes them and never lists them.
    write_text(tmp.path / "graphs/b.json.tmp.4242", "{\"half");
    write_text(tmp.path / "policies/c.json.tmp.1", "");
    Store s(tmp.str());
    EXPECT_EQ(s.stray_files_removed(), 2);
    EXPECT_FALSE(fs::exists(tmp.path / "graphs/b.json.tmp.4242"));
    EXPECT_EQ(s.list("graphs"), std::vector<std::string>{"a.json"});
    EXPECT_FALSE(s.has("graphs", "b.json"));
    EXPECT_EQ(*s.read("graphs", "a.json"), "{\"x\":1}");
}

TEST(ServerStore, RefusesNamesThatCouldEscape) {
    TempDir tmp;
    Store s(tmp.str());
    for (const char* bad : {"../x", "a/b", "", ".hidden", "x.tmp.1", "a\\b"})
        EXPECT_THROW(s.write("graphs", bad, "x"), mograph::InputError) << bad;
    EXPECT_THROW(s.write("../etc", "x", "x"), mograph::InputError);
    EXPECT_FALSE(s.read("graphs", "../x"));
}

TEST(ServerJobs, IdenticalIdsShareOneJob) {
    std::atomic<int> runs{0};
    std::atomic<bool> release{false};
    JobPool pool(2, 16);
    auto work = [&](Job& j) {
        ++runs;
        j.progress("work", 0.5);
        while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    };
    std::vector<std::thread> threads;
    std::vector<std::shared_ptr<Job>> got(50);
    for (int i = 0; i < 50; ++i)
        threads.emplace_back([&, i] { got[i] = pool.submit(i % 2 ? "a" : "b", "test", "/x", work).job; });
    for (auto& t : threads) t.join();
    for (int i = 2; i < 50; ++i) EXPECT_EQ(got[i], got[i % 2]);
    EXPECT_NE(got[0], got[1]);
    release = true;
    for (int k = 0; k < 2000 && pool.succeeded() < 2; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(runs, 2);
    EXPECT_EQ(pool.started(), 2u);
    EXPECT_EQ(got[0]->status_json()["state"], "done");
    EXPECT_EQ(got[0]->status_json()["progress"], 1.0);
    // Done jobs are returned as they are, never run again.
    auto again = pool.submit("a", "test", "/x", work);
    EXPECT_FALSE(again.created);
    EXPECT_EQ(runs, 2);
}

TEST(ServerJobs, FailuresReportTheErrorAndMayBeRetried) {
    JobPool pool(1, 4);
    auto sub = pool.submit("f", "test", "/x", [](Job&) { throw mograph::InputError("no motion in walk.bvh"); });
    for (int k = 0; k < 2000 && pool.failed() < 1; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    auto st = sub.job->status_json();
    EXPECT_EQ(st["state"], "failed");
    EXPECT_EQ(st["error"], "no motion in walk.bvh");
    auto retry = pool.submit("f", "test", "/x", [](Job&) {});
    EXPECT_TRUE(retry.created);
}

TEST(ServerJobs, TheQueueIsBounded) {
    std::atomic<bool> release{false};
    JobPool pool(1, 2);
    auto block = [&](Job&) { while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1)); };
    ASSERT_TRUE(pool.submit("1", "t", "", block).job);
    for (int k = 0; k < 2000 && pool.started() < 1; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_TRUE(pool.submit("2", "t", "", block).job);
    EXPECT_TRUE(pool.submit("3", "t", "", block).job);
    EXPECT_FALSE(pool.submit("4", "t", "", block).job);  // two waiting already
    release = true;
}
