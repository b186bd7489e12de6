// mograph-server --mpi: a graph build handed to `<launcher> mograph graph build-job DIR` stores
// the same bytes as an in-process build; a failing or cancelled child fails the job, names the
// rank, stores nothing and leaves no job folder; the command is never given to a shell.
#include "server_test_support.hpp"

#include <sys/stat.h>

#include "child_process.hpp"
#include "mograph/bvh.hpp"
#include "mograph/error.hpp"
#include "mograph/synthetic.hpp"
#include "mpi_build.hpp"

using nlohmann::json;
using namespace mograph::test;
namespace fs = std::filesystem;

namespace {

const char* const kMpirun = "mpirun -np 2 --oversubscribe --allow-run-as-root";

bool have_mpi() {
#ifdef MOGRAPH_TESTS_HAVE_MPI
    return std::system("command -v mpirun > /dev/null 2>&1") == 0;
#else
    return false;  // mograph was built without MPI
#endif
}

std::string walker_bvh(double seconds) {
    mograph::WalkerOptions wo;
    wo.seconds = seconds;
    return mograph::write_bvh(mograph::make_walker(wo));
}

mograph::server::ServerOptions options(const fs::path& store, const std::string& mpi = "") {
    mograph::server::ServerOptions o;
    o.store_dir = store.string();
    o.mpi = mpi;
    if (!mpi.empty()) o.mograph = MOGRAPH_CLI;
    return o;
}

std::string upload(httplib::Client& c, const std::string& name, const std::string& bytes) {
    auto r = c.Post(("/api/motions?name=" + name).c_str(), bytes, "application/octet-stream");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no reply");
    return body_json(r).value("id", "");
}

// Posts a build and waits for its job; returns {id, final status}.
std::pair<std::string, json> build(httplib::Client& c, const json& request) {
    auto r = c.Post("/api/graphs", request.dump(), "application/json");
    EXPECT_TRUE(r && (r->status == 202 || r->status == 200)) << (r ? r->body : "no reply");
    const std::string id = body_json(r).value("id", "");
    return {id, wait_job(c, id)};
}

std::string get(httplib::Client& c, const std::string& path) {
    auto r = c.Get(path.c_str());
    EXPECT_TRUE(r && r->status == 200) << path << ": " << (r ? r->body : "no reply");
    return r ? r->body : "";
}

// What a build must leave behind when it fails: no graph file, no job folder.
void expect_nothing_stored(const fs::path& store) {
    EXPECT_TRUE(fs::is_empty(store / "graphs")) << "a failed build stored files";
    EXPECT_TRUE(!fs::exists(store / "tmp") || fs::is_empty(store / "tmp")) << "the job folder was left";
}

// An executable script (the tests' stand-ins for a launcher; the server itself runs no shell).
std::string script(const fs::path& path, const std::string& body) {
    write_text(path, "#!/bin/sh\n" + body);
    fs::permissions(path, fs::perms::owner_all);
    return path.string();
}

}  // namespace

// (a) The walker and an uploaded BVH, built by two ranks: every stored byte of the graph, its
// viewer frames and its grid picture equals an in-process build's; so do the summaries but for
// the build's timings.
TEST(ServerMpi, TwoRanksStoreTheSameBytesAsAnInProcessBuild) {
    if (!have_mpi()) GTEST_SKIP() << "no mpirun, or mograph built without MPI";
    TempDir tmp;
    LocalServer here(options(tmp.path / "here"));
    LocalServer mpi(options(tmp.path / "mpi", kMpirun));
    auto ch = here.client(), cm = mpi.client();
    const std::string bvh = walker_bvh(8.0);
    const std::string up = upload(ch, "walk8.bvh", bvh);
    ASSERT_EQ(upload(cm, "walk8.bvh", bvh), up);
    for (const json& request : {json{{"datasets", {"walker"}}},
                                json{{"datasets", {up}}, {"params", {{"ratio", 0.3}}}}}) {
        const auto [id, st] = build(cm, request);
        ASSERT_EQ(st["state"], "done") << request.dump() << ": " << st.dump();
        const auto [id_here, st_here] = build(ch, request);
        ASSERT_EQ(st_here["state"], "done") << st_here.dump();
        ASSERT_EQ(id, id_here);
        const std::string base = "/api/graphs/" + id;
        for (const char* part : {"/graph", "/grid.png", "/grid.f32", "/motion?clip=0"}) {
            const std::string a = get(cm, base + part), b = get(ch, base + part);
            EXPECT_GT(a.size(), 100u) << part;
            EXPECT_TRUE(a == b) << request.dump() << part << ": the MPI build stored other bytes (" << a.size()
                                << " against " << b.size() << ")";
        }
        json sa = json::parse(get(cm, base)), sb = json::parse(get(ch, base));
        for (json* s : {&sa, &sb}) s->at("report").erase("seconds"), s->at("report").erase("stage_seconds");
        EXPECT_EQ(sa, sb);
    }
    EXPECT_TRUE(fs::is_empty(tmp.path / "mpi" / "tmp"));  // the job folders are gone
}

// (b) A launcher that fails: the job fails with how it ended, nothing is stored.
TEST(ServerMpi, AFailingChildFailsTheJobAndStoresNothing) {
    TempDir tmp;
    const std::string launcher =
        script(tmp.path / "fails.sh", "echo 'progress grid 0.5'\necho 'mograph: error: something broke' >&2\nexit 3\n");
    LocalServer s(options(tmp.path / "store", launcher));
    auto c = s.client();
    const auto [id, st] = build(c, {{"datasets", {"walker"}}});
    ASSERT_EQ(st["state"], "failed") << st.dump();
    EXPECT_EQ(st["error"], "the MPI build exited with code 3: mograph: error: something broke");
    expect_nothing_stored(tmp.path / "store");
    auto r = c.Get(("/api/graphs/" + id).c_str());
    EXPECT_EQ(r->status, 422);
    EXPECT_NE(body_json(r)["error"].get<std::string>().find("exited with code 3"), std::string::npos);
    // A launcher that exits 0 without writing the graph fails the job too.
    const std::string silent = script(tmp.path / "silent.sh", "exit 0\n");
    LocalServer s2(options(tmp.path / "store2", silent));
    auto c2 = s2.client();
    const auto [id2, st2] = build(c2, {{"datasets", {"walker"}}});
    ASSERT_EQ(st2["state"], "failed") << st2.dump();
    EXPECT_NE(st2["error"].get<std::string>().find("wrote no graph"), std::string::npos) << st2.dump();
    expect_nothing_stored(tmp.path / "store2");
}

// The child's progress lines reach the job's status while it runs.
TEST(ServerMpi, ProgressLinesOfTheChildAreTheJobsProgress) {
    TempDir tmp;
    const fs::path go = tmp.path / "go";
    const std::string launcher = script(tmp.path / "slow.sh", "echo 'progress grid 0.25'\nwhile [ ! -e '" + go.string() +
                                                                  "' ]; do sleep 0.05; done\nexit 1\n");
    LocalServer s(options(tmp.path / "store", launcher));
    auto c = s.client();
    auto r = c.Post("/api/graphs", R"({"datasets": ["walker"]})", "application/json");
    const std::string id = body_json(r)["id"];
    json st = json::object();
    for (int i = 0; i < 400 && st.value("stage", "") != "grid"; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
        st = body_json(c.Get(("/api/jobs/" + id).c_str()));
    }
    EXPECT_EQ(st["stage"], "grid") << st.dump();
    EXPECT_EQ(st["progress"], 0.25);
    write_text(go, "");
    EXPECT_EQ(wait_job(c, id)["state"], "failed");
}

// (b) A real MPI job in which rank 1's copy of the job folder lacks the uploaded file: the job
// fails naming rank 1 and the file, and nothing is stored.
TEST(ServerMpi, AMissingInputOnOneRankNamesTheRank) {
    if (!have_mpi()) GTEST_SKIP() << "no mpirun, or mograph built without MPI";
    TempDir tmp;
    // Called as: launcher MOGRAPH graph build-job DIR. Rank 1 reads a copy of DIR without in/0-0,
    // as a node whose copy of the folder is incomplete would.
    const std::string launcher = script(tmp.path / "launch.sh",
                                        "cp -r \"$4\" \"$4-rank1\" && rm \"$4-rank1/in/0-0\"\n"
                                        "mpirun --oversubscribe --allow-run-as-root -np 1 \"$1\" \"$2\" \"$3\" \"$4\" : "
                                        "-np 1 \"$1\" \"$2\" \"$3\" \"$4-rank1\"\n"
                                        "rc=$?\nrm -rf \"$4-rank1\"\nexit $rc\n");
    LocalServer s(options(tmp.path / "store", launcher));
    auto c = s.client();
    const std::string up = upload(c, "walk6.bvh", walker_bvh(6.0));
    const auto [id, st] = build(c, {{"datasets", {up}}});
    ASSERT_EQ(st["state"], "failed") << st.dump();
    const std::string error = st["error"];
    EXPECT_NE(error.find("could not be read on 1 of 2 ranks; rank 1: cannot read in/0-0 (walk6.bvh of dataset " + up + ")"),
              std::string::npos) << error;
    EXPECT_EQ(error.find("rank 0:"), std::string::npos) << error;
    expect_nothing_stored(tmp.path / "store");
}

// A rank that dies: mpirun's word on it is the job's error.
TEST(ServerMpi, ARankThatDiesFailsTheJobNamingIt) {
    if (!have_mpi()) GTEST_SKIP() << "no mpirun, or mograph built without MPI";
    TempDir tmp;
    const std::string launcher = script(tmp.path / "launch.sh",
                                        "exec mpirun --oversubscribe --allow-run-as-root -np 1 \"$1\" \"$2\" \"$3\" \"$4\" : "
                                        "-np 1 sh -c 'sleep 0.2; kill -9 $$'\n");
    LocalServer s(options(tmp.path / "store", launcher));
    auto c = s.client();
    const auto [id, st] = build(c, {{"datasets", {"walker"}}});
    ASSERT_EQ(st["state"], "failed") << st.dump();
    const std::string error = st["error"];
    EXPECT_EQ(error.rfind("the MPI build exited with code ", 0), 0u) << error;
    EXPECT_NE(error.find("process rank 1 "), std::string::npos) << error;
    EXPECT_NE(error.find("signal 9"), std::string::npos) << error;
    expect_nothing_stored(tmp.path / "store");
}

// Shutting the server down stops a running MPI job's child, and the job folder goes.
TEST(ServerMpi, ShutdownStopsTheChild) {
    TempDir tmp;
    const fs::path pid_file = tmp.path / "child.pid";
    const std::string launcher = script(tmp.path / "hang.sh", "echo $$ > '" + pid_file.string() + "'\nexec sleep 60\n");
    auto s = std::make_unique<LocalServer>(options(tmp.path / "store", launcher));
    auto c = s->client();
    c.Post("/api/graphs", R"({"datasets": ["walker"]})", "application/json");
    for (int i = 0; i < 400 && !fs::exists(pid_file); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the pid is written
    const pid_t child = std::atoi(read_file_text(pid_file).c_str());
    ASSERT_GT(child, 0);
    ASSERT_EQ(::kill(child, 0), 0) << "the child is not running";
    const auto t0 = std::chrono::steady_clock::now();
    s.reset();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10)) << "shutdown waited for the child";
    EXPECT_NE(::kill(child, 0), 0) << "the child outlived the server";
    expect_nothing_stored(tmp.path / "store");
}

// A server killed with SIGKILL takes its child along (parent-death signal); the next start clears
// the job folder it left.
TEST(ServerMpi, AKilledServerTakesItsChildAlong) {
    TempDir tmp;
    const fs::path store = tmp.path / "store", pid_file = tmp.path / "child.pid";
    const std::string launcher = script(tmp.path / "hang.sh", "echo $$ > '" + pid_file.string() + "'\nexec sleep 60\n");
    pid_t child = 0;
    {
        SpawnedServer s({"--port", "0", "--store", store.string(), "--mpi", launcher, "--mograph", MOGRAPH_CLI});
        ASSERT_GT(s.port, 0);
        auto c = s.client();
        c.Post("/api/graphs", R"({"datasets": ["walker"]})", "application/json");
        for (int i = 0; i < 400 && !fs::exists(pid_file); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        child = std::atoi(read_file_text(pid_file).c_str());
        ASSERT_GT(child, 0);
        EXPECT_FALSE(fs::is_empty(store / "tmp"));
        s.kill9();
    }
    // Gone, or a zombie nobody in this container reaps.
    auto gone = [&] {
        const std::string stat = read_file_text("/proc/" + std::to_string(child) + "/stat");
        const auto close = stat.rfind(')');
        return stat.empty() || (close != std::string::npos && stat.compare(close + 2, 1, "Z") == 0);
    };
    for (int i = 0; i < 200 && !gone(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    EXPECT_TRUE(gone()) << "the build outlived the killed server";
    SpawnedServer again({"--port", "0", "--store", store.string()});
    ASSERT_GT(again.port, 0);
    EXPECT_TRUE(fs::is_empty(store / "tmp"));
}

// No shell: the words are the program and its arguments; ; $( ) and quotes are not commands.
TEST(ServerMpi, TheCommandIsSplitIntoWordsNeverGivenToAShell) {
    using mograph::server::split_command_words;
    EXPECT_EQ(split_command_words("  mpirun -np 8\t--host 'a b' \"c \\\"d\\\"\" e\\ f ", "--mpi"),
              (std::vector<std::string>{"mpirun", "-np", "8", "--host", "a b", "c \"d\"", "e f"}));
    EXPECT_EQ(split_command_words("echo $(touch x); rm", "--mpi"),
              (std::vector<std::string>{"echo", "$(touch", "x);", "rm"}));
    EXPECT_THROW(split_command_words("mpirun 'np", "--mpi"), mograph::InputError);
    EXPECT_THROW(split_command_words("   ", "--mpi"), mograph::InputError);

    TempDir tmp;
    const fs::path marker = tmp.path / "injected";
    LocalServer s(options(tmp.path / "store", "echo $(touch " + marker.string() + ")"));
    auto c = s.client();
    const auto [id, st] = build(c, {{"datasets", {"walker"}}});
    EXPECT_EQ(st["state"], "failed") << st.dump();  // echo wrote no graph
    EXPECT_FALSE(fs::exists(marker)) << "a shell ran the command";
    expect_nothing_stored(tmp.path / "store");
}

TEST(ServerMpi, BadLaunchersAreRefusedAtStart) {
    TempDir tmp;
    for (const auto& [mpi, message] : std::vector<std::pair<std::string, std::string>>{
             {"no-such-launcher-here -np 2", "--mpi: no program 'no-such-launcher-here' on PATH"},
             {"mpirun 'np 2", "--mpi: unterminated ' quote"}}) {
        SpawnedServer s({"--port", "0", "--store", (tmp.path / "s").string(), "--mpi", mpi, "--mograph", MOGRAPH_CLI},
                        {}, (tmp.path / "err.txt").string());
        EXPECT_EQ(s.wait_exit(), 2) << mpi;
        EXPECT_NE(read_file_text(tmp.path / "err.txt").find(message), std::string::npos) << read_file_text(tmp.path / "err.txt");
    }
    EXPECT_THROW(mograph::server::make_mpi_launcher("true", (tmp.path / "nothing").string(), ""), mograph::InputError);
    // Without --mograph: the mograph beside the server's executable (build/ and build/server/).
    const fs::path bin = tmp.path / "build";
    fs::create_directories(bin / "server");
    script(bin / "mograph", "exit 0\n");
    EXPECT_EQ(mograph::server::make_mpi_launcher("true", "", (bin / "server" / "mograph-server").string()).mograph,
              (bin / "mograph").string());
    EXPECT_THROW(mograph::server::make_mpi_launcher("true", "", (tmp.path / "elsewhere" / "mograph-server").string()),
                 mograph::InputError);
}

TEST(ServerMpi, HelpNamesTheOptions) {
    TempDir tmp;
    SpawnedServer s({"--help"});
    EXPECT_EQ(s.wait_exit(), 0);
    const std::string help = s.first_line + s.rest_of_stdout();
    EXPECT_NE(help.find("--mpi"), std::string::npos) << help;
    EXPECT_NE(help.find("mograph graph build-job DIR"), std::string::npos) << help;
    EXPECT_NE(help.find("--mograph"), std::string::npos) << help;
}

TEST(ServerMpi, ErrorLinesPreferMographsOwn) {
    using mograph::server::child_error_lines;
    EXPECT_EQ(child_error_lines("----\nMPI_ABORT was invoked on rank 0\n----\nrank 0: 100 window pairs (50.0 %)\nmograph: bad input\n"
                                "rank 1: mograph: error: out of memory\nmograph: bad input\n"),
              "mograph: bad input; rank 1: mograph: error: out of memory");
    EXPECT_EQ(child_error_lines("a\n\nb\nc\nd\ne\n"), "b; c; d; e");
    EXPECT_EQ(child_error_lines("mpirun noticed that process rank 1 with PID 7 on node n exited on signal 9 (Killed).\n"),
              "mpirun noticed that process rank 1 with PID 7 on node n exited on signal 9 (Killed).");
    EXPECT_EQ(child_error_lines(""), "(nothing on stderr)");
}
