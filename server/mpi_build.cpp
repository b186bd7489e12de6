#include "mpi_build.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "child_process.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/json_text.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace mograph::server {

std::string this_executable() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string() : p.string();
}

MpiLauncher make_mpi_launcher(const std::string& command, const std::string& mograph, const std::string& server_exe) {
    MpiLauncher l;
    l.command = split_command_words(command, "--mpi");
    l.command[0] = find_program(l.command[0], "--mpi");
    if (!mograph.empty()) {
        l.mograph = find_program(mograph, "--mograph");
    } else {
        // The build puts mograph-server in <build>/server/ and mograph in <build>/; an install
        // puts both in one bin/ folder.
        const fs::path dir = fs::path(server_exe).parent_path();
        for (const fs::path& p : {dir / "mograph", dir.parent_path() / "mograph"}) {
            std::error_code ec;
            if (!server_exe.empty() && fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) {
                l.mograph = p.string();
                break;
            }
        }
        if (l.mograph.empty())
            throw InputError("--mpi: no mograph program next to mograph-server (in its folder or the one above); "
                             "name it with --mograph PATH");
    }
    // Absolute: the ranks may start in another folder (or on another node sharing the disk).
    l.mograph = fs::absolute(l.mograph).lexically_normal().string();
    return l;
}

std::string child_error_lines(const std::string& text, size_t max_chars) {
    std::vector<std::string> lines, own;
    for (size_t at = 0; at < text.size();) {
        size_t end = text.find('\n', at);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(at, end - at);
        at = end + 1;
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (line.empty() || line.find_first_not_of("-=* ") == std::string::npos) continue;  // blank, rules
        lines.push_back(line);
        // mograph's own messages (rank 0's, or "rank N: mograph: ...") and mpirun's line on a
        // rank that died ("mpirun noticed that process rank 1 ... exited on signal 9").
        const bool ours = line.find("mograph:") != std::string::npos ||
                          line.find("noticed that process rank") != std::string::npos;
        bool seen = false;
        for (const auto& o : own) seen = seen || o == line;
        if (ours && !seen) own.push_back(line);
    }
    if (own.empty())
        own.assign(lines.size() > 4 ? lines.end() - 4 : lines.begin(), lines.end());
    std::string out;
    for (const auto& l : own) out += (out.empty() ? "" : "; ") + l;
    if (out.empty()) out = "(nothing on stderr)";
    if (out.size() > max_chars) out = out.substr(0, max_chars) + "...";
    return out;
}

namespace {

// The job folder goes whatever happens.
struct RemovedAtEnd {
    std::string path;
    ~RemovedAtEnd() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

void write_whole(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write the job folder's " + fs::path(path).filename().string());
}

// "progress STAGE FRACTION", also behind mpirun's --tag-output prefix ("[1,0]<stdout>:").
bool parse_progress(const std::string& line, std::string& stage, double& fraction) {
    size_t at = line.find("progress ");
    if (at == std::string::npos || (at > 0 && line[at - 1] != ':')) return false;
    const size_t last = line.rfind(' ');
    if (last <= at + 9) return false;
    stage = line.substr(at + 9, last - at - 9);
    char* end = nullptr;
    fraction = std::strtod(line.c_str() + last + 1, &end);
    return end && *end == '\0' && !stage.empty() && fraction >= 0 && fraction <= 1;
}

}  // namespace

std::vector<GraphFile> build_graph_with_mpi(const MpiLauncher& launcher, Store& store,
                                            const std::vector<GraphDataset>& datasets, const json& params,
                                            int grid_size, const Progress& progress,
                                            const std::function<bool()>& cancelled) {
    const std::string dir = fs::absolute(store.make_temp_dir("graph-job")).string();
    RemovedAtEnd folder{dir};
    GraphJob job;
    job.request = graph_request_from_json(params);  // normalized already
    job.grid_size = grid_size;
    fs::create_directories(fs::path(dir) / "in");
    for (size_t d = 0; d < datasets.size(); ++d) {
        job.datasets.push_back({datasets[d].id, datasets[d].walker, {}});
        for (size_t f = 0; f < datasets[d].files.size(); ++f) {
            write_whole((fs::path(dir) / graph_job_input(d, f)).string(), datasets[d].files[f].bytes);
            job.datasets.back().files.push_back({datasets[d].files[f].name, ""});
        }
    }
    write_whole((fs::path(dir) / kGraphJobFile).string(), dump_json(graph_job_json(job)));

    std::vector<std::string> argv = launcher.command;  // words, never a shell line
    for (const std::string& w : {launcher.mograph, std::string("graph"), std::string("build-job"), dir}) argv.push_back(w);
    const ChildResult r = run_child(argv, [&](const std::string& line) {
        std::string stage;
        double fraction = 0;
        if (progress && parse_progress(line, stage, fraction)) progress(stage, fraction);
    }, cancelled);
    if (r.cancelled) throw std::runtime_error("the MPI build was stopped: the server is shutting down");
    if (r.signal || r.exit_code != 0)
        throw std::runtime_error("the MPI build " + r.describe() + ": " + child_error_lines(r.stderr_tail));

    const fs::path done = fs::path(dir) / kGraphJobDone;
    std::error_code ec;
    if (!fs::is_regular_file(done, ec))
        throw std::runtime_error("the MPI build exited with code 0 but wrote no graph (its job folder has no '" +
                                 std::string(kGraphJobDone) + "'): " + child_error_lines(r.stderr_tail));
    const json manifest = json::parse(read_file(done.string()), nullptr, false);
    std::vector<GraphFile> files;
    for (const std::string& suffix : graph_job_done_from_json(manifest, "the MPI build's 'done' file"))
        files.push_back({suffix, read_file((fs::path(dir) / kGraphJobOut / suffix).string(), UINT64_MAX)});
    return files;
}

}  // namespace mograph::server
