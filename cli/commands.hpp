// Each cli/cmd_*.cpp adds its subcommand to the app through MOGRAPH_COMMAND, so commands live in
// separate files and main.cpp never changes. Handlers throw; main turns errors into exit codes:
// 0 ok, 1 failure, 2 bad input (mograph::InputError / ParseError, CLI11 parse errors).
#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace mograph::cli {

using CommandSetup = void (*)(CLI::App& app);
int register_command(const char* name, CommandSetup setup);

// A one-line progress bar on stderr: "grid  [#######.....]  58%  3.1 s". Redraws at most ~10/s.
class ProgressBar {
public:
    explicit ProgressBar(bool enabled = true);
    void operator()(const std::string& stage, double fraction);
    void done();
private:
    bool enabled_;
    std::string stage_;
    double start_ = 0, last_draw_ = -1;
};

double now_seconds();

}  // namespace mograph::cli

#define MOGRAPH_COMMAND(name, fn) \
    static const int mograph_command_##fn = ::mograph::cli::register_command(name, fn)
