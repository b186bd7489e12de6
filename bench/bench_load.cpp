// Loader benchmark (plain program; prints figures and ratios, asserts nothing): how close the text
// loaders run to input/output speed. For each group of real files it times, best of N runs,
//   floor: reading the same bytes from disk (read(2) into one reused buffer, from the page cache)
//          plus one memchr pass counting the lines - the least any loader has to do;
//   load:  read_file + parse (what load_asf_amc / load_bvh do),
// and prints load / floor, the parse rate in MB/s and the page faults of one load (a loader that
// grows its arrays frame by frame faults on every reallocation).
// Groups: CMU subject 16 (16.asf + its 10 AMC walks) and the six CMU BVH files.
// Then the graph files in `mograph train`'s run: subject 16's graph (default parameters) written
// and read as JSON and as binary (best of N), against one default training run (exp1, paper mode)
// on it, as the share of train's time that goes to loading the graph.
// Usage: bench_load [DATA_DIR (default $MOGRAPH_DATA_DIR or ../shared/mocap)] [runs (default 9)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <string_view>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "mograph/asf_amc.hpp"
#include "mograph/bvh.hpp"
#include "mograph/environment.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/q_learning.hpp"
#include "mograph/schedule.hpp"

using namespace mograph;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

long minor_faults() {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_minflt;
}

template <class F>
double time_of(F&& f) {
    const auto t0 = Clock::now();
    f();
    return seconds_since(t0);
}

// Lines of the bytes, by memchr: the cheapest full pass over the text.
size_t count_lines(std::string_view s) {
    size_t n = 0;
    const char* p = s.data();
    const char* e = p + s.size();
    while ((p = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p))))) ++n, ++p;
    return n;
}

struct Group {
    const char* name;
    std::vector<std::string> paths;
    size_t bytes = 0;
};

volatile size_t g_sink = 0;  // keeps the work from being optimised away

// The bytes of `path` into buf (grown, never shrunk); the size read.
size_t read_raw(const std::string& path, std::vector<char>& buf) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) return 0;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && size_t(st.st_size) + 1 > buf.size()) buf.resize(size_t(st.st_size) + 1);
    size_t n = 0;
    ssize_t got;
    while (n < buf.size() && (got = ::read(fd, buf.data() + n, buf.size() - n)) > 0) n += size_t(got);
    ::close(fd);
    return n;
}

void floor_pass(const Group& g) {
    static std::vector<char> buf;
    size_t lines = 0;
    for (const std::string& p : g.paths) {
        const size_t n = read_raw(p, buf);
        lines += count_lines(std::string_view(buf.data(), n));
    }
    g_sink = g_sink + lines;
}

// One load of the group: for ASF/AMC the first path is the ASF, the rest its AMCs.
void load_group(const Group& g, bool asf_amc) {
    size_t frames = 0;
    if (asf_amc) {
        const AsfSkeleton asf = parse_asf(read_file(g.paths[0]), g.paths[0]);
        for (size_t i = 1; i < g.paths.size(); ++i) frames += size_t(parse_amc(read_file(g.paths[i]), asf, g.paths[i]).frames());
    } else {
        for (const std::string& p : g.paths) frames += size_t(load_bvh(p).frames());
    }
    g_sink = g_sink + frames;
}

void report(const Group& g, bool asf_amc, int runs) {
    for (int w = 0; w < 2; ++w) load_group(g, asf_amc), floor_pass(g);  // warm the page cache
    // Alternate the two so a disturbance hits both alike; keep each one's best.
    double floor_s = 1e300, load_s = 1e300;
    for (int r = 0; r < runs; ++r) {
        floor_s = std::min(floor_s, time_of([&] { floor_pass(g); }));
        load_s = std::min(load_s, time_of([&] { load_group(g, asf_amc); }));
    }
    const long f0 = minor_faults();
    load_group(g, asf_amc);
    const long faults = minor_faults() - f0;
    const double mb = double(g.bytes) / 1e6;
    std::printf("[%s] %zu files, %.2f MB: floor (read + memchr) %.3f ms (%.0f MB/s), load %.3f ms (%.0f MB/s) "
                "-> load / floor = %.1fx; %ld page faults per load\n",
                g.name, g.paths.size(), mb, floor_s * 1e3, mb / floor_s, load_s * 1e3, mb / load_s, load_s / floor_s,
                faults);
}

// Graph I/O against training: what share of `mograph train GRAPH` goes to reading GRAPH.
void report_graph_io(const Group& g, int runs) {
    const MotionGraph graph = build_motion_graph(load_motions(g.paths), GraphParams{});
    const std::string json = graph_to_json(graph), bin = graph_to_binary(graph);
    double write_json = 1e300, write_bin = 1e300, read_json = 1e300, read_bin = 1e300;
    for (int r = 0; r < runs; ++r) {
        write_json = std::min(write_json, time_of([&] { g_sink = g_sink + graph_to_json(graph).size(); }));
        write_bin = std::min(write_bin, time_of([&] { g_sink = g_sink + graph_to_binary(graph).size(); }));
        read_json = std::min(read_json, time_of([&] { g_sink = g_sink + size_t(graph_from_bytes(json, "g.json").node_count()); }));
        read_bin = std::min(read_bin, time_of([&] { g_sink = g_sink + size_t(graph_from_bytes(bin, "g.bin").node_count()); }));
    }
    const double train = time_of([&] {
        Environment env(graph, EnvOptions{});
        QLearner learner(env, training_preset("exp1"), QParams{});
        learner.train();
        g_sink = g_sink + size_t(learner.episodes_done());
    });
    std::printf("[%s graph] %d nodes, %d edges: JSON %.2f MB written %.1f ms, read %.1f ms; binary %.2f MB written "
                "%.1f ms, read %.1f ms (JSON read / binary read = %.1fx)\n",
                g.name, graph.node_count(), graph.edge_count(), json.size() / 1e6, write_json * 1e3, read_json * 1e3,
                bin.size() / 1e6, write_bin * 1e3, read_bin * 1e3, read_json / read_bin);
    std::printf("[train exp1 on it] training %.1f ms; loading the graph is %.1f %% of train's time from JSON, "
                "%.1f %% from binary\n",
                train * 1e3, 100 * read_json / (read_json + train), 100 * read_bin / (read_bin + train));
}

}  // namespace

int main(int argc, char** argv) {
    const char* env = std::getenv("MOGRAPH_DATA_DIR");
    const std::string dir = argc > 1 ? argv[1] : env ? env : "../shared/mocap";
    const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 9;
    Group amc{"cmu16 asf+amc", {dir + "/cmu/asf_amc/16.asf"}};
    for (const char* t : {"12", "13", "14", "15", "16", "17", "18", "24", "26", "29"})
        amc.paths.push_back(dir + "/cmu/asf_amc/16_" + t + ".amc");
    Group bvh{"cmu bvh", {}};
    for (const char* t : {"07_01", "07_04", "08_02", "08_05", "09_01", "09_06"})
        bvh.paths.push_back(dir + "/cmu/bvh/" + t + ".bvh");
    try {
        for (Group* g : {&amc, &bvh})
            for (const std::string& p : g->paths) g->bytes += read_file(p).size();
    } catch (const InputError& e) {
        std::fprintf(stderr, "bench_load: %s (pass the mocap folder as the first argument)\n", e.what());
        return 2;
    }
    std::printf("bench_load: %s, best of %d runs each\n", dir.c_str(), runs);
    report(amc, true, runs);
    report(bvh, false, runs);
    try {
        report_graph_io(amc, runs);
    } catch (const InputError& e) {
        std::fprintf(stderr, "bench_load: %s\n", e.what());
        return 2;
    }
    return 0;
}
