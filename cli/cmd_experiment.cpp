// mograph experiment paper: the seed's experiments 1, 2-1 and 2-2 for ratios 20/25/50 %, both
// state models and both start protocols, over N seeds, with figures (SVG), metrics.json per
// configuration, summary.json, table.md and DIR/index.html.
// mograph experiment readme FILE DIR...: the README's results block from those summaries.
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "load_args.hpp"
#include "mograph/error.hpp"
#include "mograph/experiment.hpp"
#include "mograph/file_io.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/synthetic.hpp"

namespace mograph::cli {
namespace {

struct ExpArgs {
    std::vector<std::string> data;
    LoadArgs load;
    std::string out;
    ExperimentOptions opt;
    std::vector<double> ratios;
    std::string modes = "paper,relative", starts = "random,fixed", steering = "exact";
    bool quiet = false;
};

std::vector<std::string> split_commas(const std::string& s) {
    std::vector<std::string> v;
    size_t b = 0;
    while (b <= s.size()) {
        size_t e = s.find(',', b);
        if (e == std::string::npos) e = s.size();
        v.push_back(s.substr(b, e - b));
        b = e + 1;
    }
    return v;
}

// The data as skeletal motions: C3D markers become a skeleton rooted at the pelvis (markers.hpp).
std::vector<Motion> load_clips(const std::vector<std::string>& data, const LoadArgs& load) {
    std::vector<Motion> clips;
    if (data.empty()) {
        clips.push_back(make_walker());
        return clips;
    }
    clips = load_motions(data, load.options());
    if (clips.empty()) throw InputError("--data gave no motion (an ASF needs AMC files after it)");
    return clips;
}

void print_report(const ExperimentReport& rep) {
    auto st = [](const nlohmann::json& s, const char* k) {
        char b[48] = "-";
        if (s.contains(k)) {
            const auto& v = s[k];
            double half = v["lo"].is_number() ? v["hi"].get<double>() - v["mean"].get<double>() : 0.0;
            std::snprintf(b, sizeof b, "%.3f+-%.3f", v["mean"].get<double>(), half);
        }
        return std::string(b);
    };
    std::printf("%-30s %6s %14s %14s %14s %14s %14s\n", "configuration", "nodes", "horizon", "beyond", "end/path",
                "last episode", "heading deg");
    for (const auto& c : rep.configs) {
        const auto& s = c.metrics["stats"];
        std::printf("%-30s %6d %14s %14s %14s %14s %14s\n", c.id.c_str(), c.metrics["graph"]["nodes"].get<int>(),
                    st(s, "horizon_reward").c_str(), st(s, "replay_reward").c_str(), st(s, "horizon_closure").c_str(),
                    st(s, "last_episode_reward").c_str(), st(s, "heading_abs_error_deg").c_str());
    }
    const auto& v = rep.summary["verdicts"];
    if (v["protocol"].is_object()) std::printf("%s\n", v["protocol"].value("text", "").c_str());
    for (const auto& x : v["square"])
        std::printf("2-1 vs 2-2, %s, ratio %g, %s starts: %s\n", x.value("mode", "").c_str(), x.value("ratio", 0.0),
                    x.value("start", "").c_str(), x.value("verdict", "").c_str());
}

void run_paper(ExpArgs& a) {
    std::vector<Motion> clips = load_clips(a.data, a.load);
    if (a.opt.label.empty()) a.opt.label = a.data.empty() ? "walker" : base_name(a.data.front());
    if (!a.ratios.empty()) a.opt.ratios = a.ratios;
    a.opt.modes.clear();
    for (const auto& m : split_commas(a.modes)) a.opt.modes.push_back(parse_mode(m));
    a.opt.starts.clear();
    for (const auto& s : split_commas(a.starts)) a.opt.starts.push_back(parse_start(s));
    if (a.steering != "exact" && a.steering != "bins") throw InputError("--steering: use exact or bins, got '" + a.steering + "'");
    a.opt.steering = a.steering == "exact" ? Steering::ExactAngle : Steering::Bins;
    ProgressBar bar(!a.quiet);
    double t0 = now_seconds();
    ExperimentReport rep = in_stage(a.opt.label, "experiment", [&] {
        return run_paper_experiments(clips, a.opt, [&](const std::string& s, double f) { bar(s, f); });
    });
    bar.done();
    std::filesystem::create_directories(a.out);
    for (const auto& [rel, bytes] : rep.files()) {
        std::filesystem::path p = std::filesystem::path(a.out) / rel;
        std::filesystem::create_directories(p.parent_path());
        write_file_atomic(p.string(), bytes);
    }
    print_report(rep);
    std::printf("%zu configurations x %d seeds = %zu runs in %.1f s -> %s/index.html\n", rep.configs.size(), a.opt.seeds,
                rep.configs.size() * size_t(a.opt.seeds), now_seconds() - t0, a.out.c_str());
}

// The README block "paper-results" from each DIR/summary.json, in order, plus their run times.
void run_readme(const std::string& file, const std::vector<std::string>& dirs) {
    std::vector<nlohmann::json> summaries;
    std::string times;
    for (const auto& d : dirs) {
        const std::string path = (std::filesystem::path(d) / "summary.json").string();
        nlohmann::json s;
        try {
            s = nlohmann::json::parse(read_file(path));
        } catch (const nlohmann::json::exception& e) {
            throw InputError(path + ": not a summary.json of mograph experiment paper (" + e.what() + ")");
        }
        if (!s.is_object() || !s.contains("configs")) throw InputError(path + ": not a summary.json of mograph experiment paper");
        char b[128];
        std::snprintf(b, sizeof b, "%s%s %.0f s (%d runs)", times.empty() ? "" : ", ", s.value("label", std::string("?")).c_str(),
                      s["timing"].value("seconds", 0.0), s["timing"].value("runs", 0));
        times += b;
        summaries.push_back(std::move(s));
    }
    const std::string block = paper_results_markdown(summaries) + "\nRun time (2-core machine, one core used): " + times + ".\n";
    write_file_atomic(file, replace_marked_block(read_file(file), "paper-results", block));
    std::printf("%s: results of %zu data sets written between the paper-results markers\n", file.c_str(), dirs.size());
}

void setup_paper(CLI::App* cmd) {
    auto a = std::make_shared<ExpArgs>();
    auto* paper = cmd->add_subcommand("paper", "exp 1, 2-1, 2-2 for ratios 20/25/50 %, both modes and starts, N seeds: "
                                               "figures, metrics.json, summary.json, table.md, index.html");
    paper->add_option("--data", a->data, "motion files (BVH, C3D, or an ASF then its AMCs); default the built-in walker");
    a->load.add(paper);
    paper->add_option("--label", a->opt.label, "the data's name in the tables (default walker or the first file's name)");
    paper->add_option("--seeds", a->opt.seeds, "seeds per configuration, from --seed on (20)");
    paper->add_option("--starts", a->starts, "start protocols: random,fixed (default both; fixed:NODE for another node)");
    paper->add_option("--episodes", a->opt.episodes, "episodes per run (10000)");
    paper->add_option("--steps", a->opt.q.max_steps, "steps per episode, the training horizon (50)");
    paper->add_option("--mu", a->opt.q.mu, "learning rate (default: 1 in relative mode, 0.1 in paper mode)");
    paper->add_option("--gamma", a->opt.q.gamma, "discount per step (0.9)");
    paper->add_option("--epsilon", a->opt.q.epsilon, "exploration rate (default: 0.5 in relative mode, 0.1 in paper mode)");
    paper->add_option("--seed", a->opt.q.seed, "first random seed (1)");
    paper->add_option("--bins", a->opt.bins, "relative mode bins (16)");
    paper->add_option("--ratios", a->ratios, "selection ratios (0.2 0.25 0.5)");
    paper->add_option("--modes", a->modes, "paper,relative (default both)");
    paper->add_option("--replay-seconds", a->opt.replay_seconds, "seconds per direction beyond the training horizon (12)");
    paper->add_option("--heading-seconds", a->opt.heading_seconds, "exp 1 heading-error replay, seconds (30)");
    paper->add_option("--steering", a->steering, "relative replays: exact (the exact angle, default) or bins");
    paper->add_option("--course", a->opt.course_lookahead, "relative replays hold the course, aiming this many metres ahead (3; 0 = off)");
    paper->add_flag("-q,--quiet", a->quiet, "no progress bar");
    paper->add_option("--out", a->out, "output folder")->required();
    paper->callback([a] { run_paper(*a); });
}

void setup_experiment(CLI::App& app) {
    auto* cmd = app.add_subcommand("experiment", "Reproduce the paper's experiments");
    cmd->require_subcommand(1);
    setup_paper(cmd);
    auto file = std::make_shared<std::string>();
    auto dirs = std::make_shared<std::vector<std::string>>();
    auto* readme = cmd->add_subcommand("readme", "Write the results of experiment paper runs into FILE between its "
                                                 "<!-- paper-results:begin/end --> markers");
    readme->add_option("file", *file, "the README to update")->required();
    readme->add_option("dirs", *dirs, "output folders of mograph experiment paper, one per data set, in table order")->required();
    readme->callback([file, dirs] { run_readme(*file, *dirs); });
}

}  // namespace

MOGRAPH_COMMAND("experiment", setup_experiment);

}  // namespace mograph::cli
