// mograph experiment paper: the seed's experiments 1, 2-1 and 2-2 for ratios 20/25/50 %, with
// figures (SVG), metrics.json per run and DIR/index.html.
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/file_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/synthetic.hpp"

namespace mograph::cli {
namespace {

struct ExpArgs {
    std::vector<std::string> data;
    std::string out;
    ExperimentOptions opt;
    std::vector<double> ratios;
    std::string modes = "paper,relative";
    bool quiet = false;
};

void run_paper(ExpArgs& a) {
    std::vector<Motion> clips;
    if (a.data.empty()) {
        clips.push_back(make_walker());
    } else {
        for (auto& f : load_files(a.data)) {
            if (f.motion) clips.push_back(std::move(*f.motion));
            else throw InputError(f.name + ": marker data has no skeleton; convert it first");
        }
        if (clips.empty()) throw InputError("--data gave no motion (an ASF needs AMC files after it)");
    }
    if (!a.ratios.empty()) a.opt.ratios = a.ratios;
    a.opt.modes.clear();
    size_t b = 0;
    while (b <= a.modes.size()) {
        size_t e = a.modes.find(',', b);
        if (e == std::string::npos) e = a.modes.size();
        a.opt.modes.push_back(parse_mode(a.modes.substr(b, e - b)));
        b = e + 1;
    }
    ProgressBar bar(!a.quiet);
    double t0 = now_seconds();
    ExperimentReport rep = run_paper_experiments(clips, a.opt, [&](const std::string& s, double f) { bar(s, f); });
    bar.done();
    std::filesystem::create_directories(a.out);
    for (const auto& [rel, bytes] : rep.files()) {
        std::filesystem::path p = std::filesystem::path(a.out) / rel;
        std::filesystem::create_directories(p.parent_path());
        write_file_atomic(p.string(), bytes);
    }
    std::printf("%-26s %6s %6s %8s %22s %9s %8s\n", "run", "nodes", "edges", "reward", "turns (deg)", "end/path", "VI gap");
    for (const auto& r : rep.runs) {
        const auto& m = r.metrics;
        std::string turns;
        for (const auto& t : m["replay"]["turns_deg"]) {
            char buf[16];
            std::snprintf(buf, sizeof buf, "%s%.0f", turns.empty() ? "" : ",", t.get<double>());
            turns += buf;
        }
        char gap[16] = "-";
        if (m.contains("value_iteration")) std::snprintf(gap, sizeof gap, "%.3f", m["value_iteration"]["gap"].get<double>());
        std::printf("%-26s %6d %6d %8.3f %22s %9.3f %8s\n", r.id.c_str(), m["graph"]["nodes"].get<int>(),
                    m["graph"]["edges"].get<int>(), m["replay"]["mean_reward"].get<double>(), turns.empty() ? "-" : turns.c_str(),
                    m["replay"]["end_distance_over_path"].get<double>(), gap);
    }
    std::printf("%zu runs in %.1f s -> %s/index.html\n", rep.runs.size(), now_seconds() - t0, a.out.c_str());
}

void setup_experiment(CLI::App& app) {
    auto* cmd = app.add_subcommand("experiment", "Reproduce the paper's experiments");
    cmd->require_subcommand(1);
    auto a = std::make_shared<ExpArgs>();
    auto* paper = cmd->add_subcommand("paper", "exp 1, 2-1, 2-2 for ratios 20/25/50 %: figures, metrics.json, index.html");
    paper->add_option("--data", a->data, "motion files (BVH, or an ASF then its AMCs); default the built-in walker");
    paper->add_option("--episodes", a->opt.episodes, "episodes per run (10000)");
    paper->add_option("--steps", a->opt.q.max_steps, "steps per episode (50)");
    paper->add_option("--mu", a->opt.q.mu, "learning rate (default: 1 in relative mode, 0.1 in paper mode)");
    paper->add_option("--gamma", a->opt.q.gamma, "discount per step (0.9)");
    paper->add_option("--epsilon", a->opt.q.epsilon, "exploration rate (default: 0.5 in relative mode, 0.1 in paper mode)");
    paper->add_option("--seed", a->opt.q.seed, "random seed (1)");
    paper->add_option("--bins", a->opt.bins, "relative mode bins (16)");
    paper->add_option("--ratios", a->ratios, "selection ratios (0.2 0.25 0.5)");
    paper->add_option("--modes", a->modes, "paper,relative (default both)");
    paper->add_option("--replay-seconds", a->opt.replay_seconds, "seconds per direction in the greedy replay (12)");
    paper->add_flag("-q,--quiet", a->quiet, "no progress bar");
    paper->add_option("--out", a->out, "output folder")->required();
    paper->callback([a] { run_paper(*a); });
}

}  // namespace

MOGRAPH_COMMAND("experiment", setup_experiment);

}  // namespace mograph::cli
