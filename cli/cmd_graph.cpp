// mograph graph build FILES... -o graph.json : clips -> motion graph (Kovar 2002, seed §2).
// mograph graph grid-image FILES... -o grid.png : the distance grid as a picture (seed Fig.1).
// mograph graph build-job DIR : a server's build handed to an MPI job (mograph-server --mpi).
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <utility>

#include "commands.hpp"
#include "mpi_exchange.hpp"
#include "load_args.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/graph_build.hpp"
#include "mograph/graph_files.hpp"
#include "mograph/graph_io.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/json_text.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/synthetic.hpp"

namespace mograph::cli {
namespace {

struct InputArgs {
    std::vector<std::string> files;
    bool walker = false;
    double walker_seconds = 20.0;
    int walkers = 0;
    LoadArgs load_args;

    void add(CLI::App* cmd) {
        cmd->add_option("files", files, "BVH, C3D, or an ASF followed by its AMC files (none: the built-in walker)");
        cmd->add_flag("--walker", walker, "use the built-in walker (also the default without files)");
        cmd->add_option("--walker-seconds", walker_seconds, "length of the built-in walker clip");
        cmd->add_option("--walkers", walkers, "a synthetic database instead: this many walkers of varied speed and turns, "
                                              "--walker-seconds each");
        load_args.add(cmd);
    }
    std::vector<Motion> load() const {
        std::vector<Motion> clips;
        if (walkers > 0) return make_walker_corpus(walkers, walker_seconds);
        if (walker || files.empty()) {
            WalkerOptions o;
            o.seconds = walker_seconds;
            clips.push_back(make_walker(o));
        }
        if (!files.empty())
            for (auto& m : load_motions(files, load_args.options())) clips.push_back(std::move(m));
        return clips;
    }
    // What errors of later stages name: the files, or the walker.
    std::string label() const { return files.empty() ? std::string("walker") : inputs_label(files); }
};

struct GraphArgs {
    GraphParams params;
    int threads = 0;
    void add(CLI::App* cmd) {
        cmd->add_option("--threads", threads, "grid worker threads of this process (default: the cores; under mpirun, "
                                              "a node's cores split among its ranks); never changes the result");
        cmd->add_option("--window", params.window_seconds, "Kovar window in seconds (default 1/3)");
        cmd->add_option("--ratio", params.ratio, "keep this fraction of the local minima (paper: 0.2, 0.25, 0.5)");
        cmd->add_option("--threshold", params.threshold, "keep only local minima below this Eq.1 distance (0 = none)");
        cmd->add_option("--blend", params.blend_seconds, "transition length in seconds (default: the window)");
        cmd->add_option("--fps", params.fps, "resample every clip to this rate first (default 30)");
        cmd->add_option("--min-gap", params.min_clip_gap_frames, "same-clip pairs closer than this many frames are trivial (default: the window)");
    }
};

// One line per rank of a sharded build (stderr, so it never mixes with rank 0's report).
void print_rank_line(const MpiJob& mpi, const GraphBuildReport& r) {
    double grid_s = 0;
    for (auto& [stage, sec] : r.stage_seconds)
        if (stage == "grid") grid_s = sec;
    std::fprintf(stderr,
                 "rank %d: %lld window pairs (%.1f %%), grid %.2f s (%.3g pairs/s), sent %lld bytes, peak memory %.0f MB\n",
                 mpi.rank(), (long long)r.shard_pairs, r.pairs ? 100.0 * double(r.shard_pairs) / double(r.pairs) : 0.0,
                 grid_s, grid_s > 0 ? double(r.shard_pairs) / grid_s : 0.0, (long long)r.sent_bytes, peak_rss_mb());
}

void run_build(const InputArgs& in, const GraphArgs& ga, const std::string& out) {
    const std::string ext = out.size() >= 4 ? out.substr(out.size() - 4) : "";
    const bool binary = ext == ".bin";
    if (!binary && (out.size() < 5 || out.substr(out.size() - 5) != ".json"))
        throw InputError("-o " + out + ": the graph file must end in .json or .bin");
    MpiJob& mpi = mpi_job();  // under mpirun: every rank reads the inputs and computes its shard
    const bool root = mpi.rank() == 0;
    double t0 = now_seconds();
    std::vector<Motion> clips;
    std::exception_ptr failure;
    try {
        clips = in.load();
    } catch (...) {
        failure = std::current_exception();
    }
    mpi.check_loaded(failure);  // a rank that could not read its inputs ends the job, named
    const double load_s = now_seconds() - t0;
    int source_frames = 0;
    for (auto& m : clips) source_frames += m.frames();
    if (root) std::printf("loaded %zu clip(s), %d frames, in %.2f s\n", clips.size(), source_frames, load_s);
    if (root && mpi.active()) std::printf("sharded over %d rank(s)\n", mpi.size());

    ProgressBar bar(root);  // progress from rank 0 only
    GraphBuildReport r;
    MotionGraph g = in_stage(in.label(), "graph build", [&] {
        return build_motion_graph(std::move(clips), ga.params, std::ref(bar), &r, nullptr, mpi.exchange(ga.threads));
    });
    bar.done();
    if (mpi.active()) {
        std::fflush(stdout);
        print_rank_line(mpi, r);
    }
    if (!root) return;  // rank 0 writes the graph
    std::printf("resampled to %g fps: %d frames; window %d frames, blend %d frames\n", ga.params.fps, r.frames,
                r.window_frames, r.blend_frames);
    std::printf("grid: %lld window pairs, %d local minima, %d selected (ratio %g%s)\n", (long long)r.pairs,
                r.local_minima, r.selected, ga.params.ratio,
                ga.params.threshold > 0 ? (", threshold " + std::to_string(ga.params.threshold)).c_str() : "");
    if (!r.message.empty()) throw InputError("empty graph: " + r.message);
    std::printf("before SCC: %6d nodes %6d edges (%d transitions)\n", r.nodes_before, r.edges_before,
                r.transition_edges_before);
    std::printf("after SCC:  %6d nodes %6d edges (%d transitions), %d of %d frames kept (%.1f %%)\n", r.nodes_after,
                r.edges_after, r.transition_edges_after, r.frames_kept, r.frames, 100 * r.frames_kept_share);
    std::printf("time:");
    for (auto& [stage, s] : r.stage_seconds) std::printf(" %s %.3f s,", stage.c_str(), s);  // ms: small builds
    std::printf(" load %.3f s\n", load_s);
    const std::string bytes = binary ? graph_to_binary(g) : graph_to_json(g);
    write_file_atomic(out, bytes);
    std::printf("wrote %s (%zu bytes, format version %d)\n", out.c_str(), bytes.size(), MotionGraph::kFormatVersion);
}

void run_grid_image(const InputArgs& in, const GraphArgs& ga, const std::string& out, int size) {
    if (size < 16 || size > 8192) throw InputError("--size must be between 16 and 8192 pixels");
    if (mpi_job().size() > 1) throw InputError("grid-image draws the whole grid in one process: run it without mpirun");
    std::vector<Motion> clips = in.load();
    std::vector<PointClouds> clouds;
    for (auto& m : clips) clouds.push_back(motion_points(m.fps == ga.params.fps ? m : resample(m, ga.params.fps)));
    const TransitionOptions opt = transition_options(ga.params);
    ProgressBar bar;
    GridImage img = in_stage(in.label(), "grid image", [&] { return render_grid_image(clouds, opt, size, std::ref(bar)); });
    bar.done();
    const std::string png = encode_png(img);
    write_file_atomic(out, png);
    std::printf("grid of %d clip(s), window %d frames: %d local minima (green), %d selected (red), %d entries per pixel\n",
                int(clouds.size()), opt.window, img.local_minima, img.selected, img.block);
    std::printf("wrote %s (%d x %d pixels, %zu bytes)\n", out.c_str(), img.width, img.height, png.size());
}

// ---- graph build-job DIR ------------------------------------------------------------------------

// The job folder (graph_files.hpp) with every dataset file's bytes, as this rank reads it.
GraphJob read_job(const std::string& dir) {
    const std::string manifest = (std::filesystem::path(dir) / kGraphJobFile).string();
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(read_file(manifest));
    } catch (const nlohmann::json::exception& e) {
        throw InputError(std::string(kGraphJobFile) + " of the job folder is not JSON: " + e.what());
    } catch (const ParseError& e) {
        throw InputError("cannot read the job folder's " + std::string(kGraphJobFile) + ": " + e.reason);
    }
    GraphJob job = graph_job_from_json(j, kGraphJobFile);
    for (size_t d = 0; d < job.datasets.size(); ++d)
        for (size_t f = 0; f < job.datasets[d].files.size(); ++f) {
            NamedBytes& file = job.datasets[d].files[f];
            try {
                file.bytes = read_file((std::filesystem::path(dir) / graph_job_input(d, f)).string());
            } catch (const ParseError& e) {  // the folder's own path stays out of the message
                throw InputError("cannot read " + graph_job_input(d, f) + " (" + file.name + " of dataset " +
                                 job.datasets[d].id + ") in the job folder: " + e.reason);
            }
        }
    return job;
}

// A job folder is built once: its out/ is never replaced.
void check_no_output(const std::string& dir) {
    std::error_code ec;
    for (const char* name : {kGraphJobOut, kGraphJobDone})
        if (std::filesystem::exists(std::filesystem::path(dir) / name, ec))
            throw InputError(std::string("graph build-job: the job folder holds a finished build already (") + name + ")");
}

// Under mpirun, a mograph built without MPI would run N whole builds that all write DIR/out.
void refuse_launcher_without_mpi() {
#ifndef MOGRAPH_HAVE_MPI
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* n = std::getenv(v); n && std::atoi(n) > 1)
            throw InputError("graph build-job: this mograph was built without MPI, so it cannot be one of " +
                             std::string(n) + " ranks (configure with MPI found, or run it without mpirun)");
#endif
}

// Rank 0's progress as lines a server reads ("progress grid 0.4200"), at most one per 1 %.
struct ProgressLines {
    bool enabled;
    std::string stage;
    double last = -1;
    void operator()(const std::string& s, double fraction) {
        if (!enabled || (s == stage && (fraction == last || (fraction < 1.0 && fraction - last < 0.01)))) return;
        stage = s;
        last = fraction;
        std::printf("progress %s %.4f\n", s.c_str(), std::clamp(fraction, 0.0, 1.0));
        std::fflush(stdout);
    }
};

// Every rank reads DIR (each its own copy on its own node, or one shared disk); the load is
// agreed on collectively, so a rank that cannot read its inputs ends the job with its name
// instead of leaving the others waiting in the build's first exchange.
std::vector<GraphFile> build_job_files(const std::string& dir, int threads) {
    MpiJob& mpi = mpi_job();
    GraphJob job;
    std::exception_ptr failure;
    try {
        if (mpi.rank() == 0) check_no_output(dir);
        job = read_job(dir);
    } catch (...) {
        failure = std::current_exception();
    }
    mpi.check_loaded(failure);
    const ShardExchange* ex = mpi.exchange(threads);
    ProgressLines progress{mpi.rank() == 0};
    GraphBuildReport report;
    std::vector<GraphFile> files = in_stage("the job folder's datasets", "graph build-job", [&] {
        return build_graph_files(job.datasets, job.request, job.grid_size, std::ref(progress), ex, &report);
    });
    if (mpi.active()) print_rank_line(mpi, report);
    return files;
}

// Rank 0: every file into a fresh folder, which becomes DIR/out whole, then DIR/done. A failure
// leaves no out/ (or, failing at the very end, no done: a reader trusts out/ only with done).
void write_job_output(const std::string& dir, const std::vector<GraphFile>& files) {
    namespace fs = std::filesystem;
    check_no_output(dir);
    const fs::path out = fs::path(dir) / kGraphJobOut, done = fs::path(dir) / kGraphJobDone;
    std::error_code ec;
    const fs::path tmp = fs::path(dir) / ("out.tmp." + std::to_string(::getpid()));
    try {
        fs::create_directory(tmp);
        for (const GraphFile& f : files) write_file_atomic((tmp / f.suffix).string(), f.bytes);
        if (std::rename(tmp.c_str(), out.c_str()) != 0)
            throw InputError(std::string("graph build-job: cannot rename the output folder to out/: ") + std::strerror(errno));
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
    write_file_atomic(done.string(), dump_json(graph_job_done_json(files)));
}

void run_build_job(const std::string& dir, int threads) {
    refuse_launcher_without_mpi();
    const std::vector<GraphFile> files = build_job_files(dir, threads);
    if (mpi_job().rank() == 0) write_job_output(dir, files);
}

void setup_graph(CLI::App& app) {
    auto* graph = app.add_subcommand("graph", "Build motion graphs and draw their distance grids");
    graph->require_subcommand(1);

    auto* build = graph->add_subcommand("build", "Clips -> motion graph (nodes, edges, SCC pruning), written as JSON or binary");
    auto bin = std::make_shared<InputArgs>();
    auto bga = std::make_shared<GraphArgs>();
    auto bout = std::make_shared<std::string>("graph.json");
    bin->add(build);
    bga->add(build);
    build->add_option("-o,--output", *bout, "graph file: .json or .bin");
    build->callback([=] { run_build(*bin, *bga, *bout); });

    auto* grid = graph->add_subcommand("grid-image", "The Eq.1 distance grid as a PNG (grey distances, green local minima, red selected)");
    auto gin = std::make_shared<InputArgs>();
    auto gga = std::make_shared<GraphArgs>();
    auto gout = std::make_shared<std::string>("grid.png");
    auto size = std::make_shared<int>(1024);
    gin->add(grid);
    gga->add(grid);
    grid->add_option("-o,--output", *gout, "PNG file");
    grid->add_option("--size", *size, "largest side in pixels (the grid is downsampled to fit)");
    grid->callback([=] { run_grid_image(*gin, *gga, *gout, *size); });

    auto* job = graph->add_subcommand("build-job", "Build the graph a job folder describes (what mograph-server --mpi hands "
                                                   "to 'mpirun ... mograph graph build-job DIR'): every rank reads DIR, "
                                                   "rank 0 writes DIR/out and then DIR/done, and prints "
                                                   "'progress STAGE FRACTION' lines");
    auto dir = std::make_shared<std::string>();
    auto jthreads = std::make_shared<int>(0);
    job->add_option("dir", *dir, "the job folder (job.json, in/)")->required();
    job->add_option("--threads", *jthreads, "grid worker threads of this process (default: a node's cores split among its ranks)");
    job->callback([=] { run_build_job(*dir, *jthreads); });
}

}  // namespace
MOGRAPH_COMMAND("graph", setup_graph);
}  // namespace mograph::cli
