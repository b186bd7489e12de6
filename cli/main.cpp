// mograph: the command line face of the core. Subcommands live in cli/cmd_*.cpp.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <malloc.h>
#include <utility>
#include <vector>
#include <unistd.h>

#include "commands.hpp"
#include "mpi_exchange.hpp"
#include "mograph/error.hpp"

namespace mograph::cli {

static std::vector<std::pair<std::string, CommandSetup>>& registry() {
    static std::vector<std::pair<std::string, CommandSetup>> r;
    return r;
}

int register_command(const char* name, CommandSetup setup) {
    registry().emplace_back(name, setup);
    return int(registry().size());
}

double now_seconds() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled && isatty(2)) { start_ = now_seconds(); }

void ProgressBar::operator()(const std::string& stage, double fraction) {
    if (!enabled_) return;
    double t = now_seconds();
    if (stage != stage_) { if (!stage_.empty()) std::fputc('\n', stderr); stage_ = stage; start_ = t; last_draw_ = -1; }
    if (fraction < 1.0 && last_draw_ >= 0 && t - last_draw_ < 0.1) return;
    last_draw_ = t;
    fraction = std::clamp(fraction, 0.0, 1.0);
    const int width = 30;
    int fill = int(fraction * width + 0.5);
    std::fprintf(stderr, "\r%-8s [%s%s] %3d%%  %.1f s", stage.c_str(), std::string(fill, '#').c_str(),
                 std::string(width - fill, '.').c_str(), int(fraction * 100 + 0.5), t - start_);
    std::fflush(stderr);
}

void ProgressBar::done() {
    if (enabled_ && !stage_.empty()) std::fputc('\n', stderr);
    stage_.clear();
}

}  // namespace mograph::cli

// "graph build": the subcommands the user gave, for errors no stage named.
static std::string command_path(const CLI::App& app) {
    std::string path;
    for (const CLI::App* a = &app;;) {
        auto subs = a->get_subcommands();
        if (subs.empty()) break;
        a = subs.front();
        path += (path.empty() ? "" : " ") + a->get_name();
    }
    return path.empty() ? "mograph" : path;
}

// A CLI run is short and allocates big arrays (clips, clouds, tiles, the graph's blends) that
// come and go: glibc would map each one afresh and give it back on free, and the next one faults
// its pages in again. Keeping freed memory for reuse takes a fifth off a subject-16 build.
static void keep_freed_memory() {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // blocks under 32 MB come from the heap, reused
    mallopt(M_TRIM_THRESHOLD, 256 << 20); // and the heap's top is not handed back below 256 MB
}

int main(int argc, char** argv) {
    keep_freed_memory();
    mograph::cli::MpiJob mpi(&argc, &argv);  // a no-op unless started by mpirun
    CLI::App app{"mograph: motion graphs from motion capture, and reinforcement learning to walk them"};
    app.require_subcommand(1);
    auto& reg = mograph::cli::registry();
    std::sort(reg.begin(), reg.end());
    for (auto& [name, setup] : reg) setup(app);
    // Under mpirun every rank meets the same bad input, and rank 0 alone says so; a failure once
    // the ranks exchange data is one rank's own, so it speaks and aborts the job.
    auto fail = [&](int code, const std::string& message) {
        if (mpi.rank() == 0 || !mpi.active()) std::cerr << message << "\n";
        else if (mpi.exchanged()) std::cerr << "rank " << mpi.rank() << ": " << message << "\n";
        if (mpi.active()) mpi.fail(code);
        return code;
    };
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int code = mpi.rank() == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
        code = code == 0 ? 0 : 2;
        if (mpi.active() && code != 0) mpi.fail(code);
        return code;
    } catch (const mograph::InputError& e) {
        return fail(2, std::string("mograph: ") + e.what());
    } catch (const mograph::StageError& e) {  // names the input and the stage already
        return fail(1, std::string("mograph: error: ") + e.what());
    } catch (const std::bad_alloc&) {
        return fail(1, "mograph: error: " + command_path(app) + ": out of memory");
    } catch (const std::exception& e) {  // a stage no command wrapped: name the command at least
        return fail(1, "mograph: error: " + command_path(app) + ": " + e.what());
    }
    return 0;
}
