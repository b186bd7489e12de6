#include "child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "mograph/error.hpp"

namespace mograph::server {

std::vector<std::string> split_command_words(const std::string& line, const std::string& what) {
    std::vector<std::string> words;
    std::string word;
    bool in_word = false;
    char quote = 0;
    for (size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quote == '\'') {
            if (c == '\'') quote = 0;
            else word += c;
        } else if (quote == '"') {
            if (c == '"') quote = 0;
            else if (c == '\\' && i + 1 < line.size() && std::strchr("\"\\$`", line[i + 1])) word += line[++i];
            else word += c;
        } else if (c == ' ' || c == '\t' || c == '\n') {
            if (in_word) words.push_back(word), word.clear(), in_word = false;
        } else {
            in_word = true;
            if (c == '\'' || c == '"') quote = c;
            else if (c == '\\' && i + 1 < line.size()) word += line[++i];
            else word += c;
        }
    }
    if (quote) throw InputError(what + ": unterminated " + std::string(1, quote) + " quote in '" + line + "'");
    if (in_word) words.push_back(word);
    if (words.empty()) throw InputError(what + ": no command given");
    return words;
}

static bool is_executable_file(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

std::string find_program(const std::string& word, const std::string& what) {
    if (word.find('/') != std::string::npos) {
        if (is_executable_file(word)) return word;
        throw InputError(what + ": " + word + " is not an executable file");
    }
    const char* path = std::getenv("PATH");
    const std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
    for (size_t at = 0;;) {
        const size_t end = dirs.find(':', at);
        std::string dir = dirs.substr(at, end == std::string::npos ? std::string::npos : end - at);
        if (dir.empty()) dir = ".";
        if (is_executable_file(dir + "/" + word)) return dir + "/" + word;
        if (end == std::string::npos) break;
        at = end + 1;
    }
    throw InputError(what + ": no program '" + word + "' on PATH");
}

std::string ChildResult::describe() const {
    if (cancelled) return "was stopped (the job was cancelled)";
    if (signal) return "was killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
    return "exited with code " + std::to_string(exit_code);
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] static void exec_child(char* const* argv, int out, int err, pid_t parent) {
    ::setpgid(0, 0);  // its own group: a cancel reaches mpirun and the ranks it started
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the server died before the line above
    const int null = ::open("/dev/null", O_RDONLY);
    if (null < 0 || ::dup2(null, 0) < 0 || ::dup2(out, 1) < 0 || ::dup2(err, 2) < 0) ::_exit(127);
    // None of the server's sockets or files: a child outliving it must not hold its port.
#ifdef SYS_close_range
    if (::syscall(SYS_close_range, 3u, ~0u, 0u) != 0)
#endif
        for (int fd = 3; fd < 65536; ++fd) ::close(fd);
    ::signal(SIGPIPE, SIG_DFL);  // the server ignores SIGPIPE; an ignored signal survives exec
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execv(argv[0], argv);
    const char msg[] = "mograph-server: cannot start the build command\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(127);
}

ChildResult run_child(const std::vector<std::string>& argv, const std::function<void(const std::string&)>& on_line,
                      const std::function<bool()>& cancelled) {
    std::vector<std::string> words = argv;  // argv's char* must stay valid until exec
    std::vector<char*> args;
    for (auto& w : words) args.push_back(w.data());
    args.push_back(nullptr);
    int out[2], err[2];
    if (::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    if (::pipe2(err, O_CLOEXEC) != 0) {
        ::close(out[0]), ::close(out[1]);
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid == 0) exec_child(args.data(), out[1], err[1], parent);
    ::close(out[1]);
    ::close(err[1]);
    if (pid < 0) {
        ::close(out[0]), ::close(err[0]);
        throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    ::setpgid(pid, pid);  // also here, so a cancel right away finds the group

    using clock = std::chrono::steady_clock;
    ChildResult r;
    int fds[2] = {out[0], err[0]};
    std::string line;
    bool exited = false, killed = false;
    int status = 0;
    clock::time_point term_at, exit_at;
    constexpr size_t kTail = 64 << 10, kLine = 64 << 10;
    char buf[8192];
    try {
        for (;;) {
            pollfd p[2];
            int n = 0;
            for (int fd : fds)
                if (fd >= 0) p[n++] = {fd, POLLIN, 0};
            ::poll(n ? p : nullptr, nfds_t(n), 100);
            for (int i = 0; i < n; ++i) {
                if (!(p[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
                const ssize_t got = ::read(p[i].fd, buf, sizeof buf);
                if (got < 0 && errno == EINTR) continue;
                const bool is_out = p[i].fd == fds[0];
                if (got <= 0) {  // end of that stream
                    ::close(p[i].fd);
                    fds[is_out ? 0 : 1] = -1;
                    if (is_out && !line.empty()) on_line(line), line.clear();
                    continue;
                }
                if (!is_out) {
                    r.stderr_tail.append(buf, size_t(got));
                    if (r.stderr_tail.size() > kTail) r.stderr_tail.erase(0, r.stderr_tail.size() - kTail);
                    continue;
                }
                for (ssize_t k = 0; k < got; ++k) {
                    if (buf[k] != '\n') {
                        if (line.size() < kLine) line += buf[k];
                        continue;
                    }
                    on_line(line);
                    line.clear();
                }
            }
            const auto now = clock::now();
            if (!exited && !r.cancelled && cancelled && cancelled()) {
                r.cancelled = true;
                term_at = now;
                ::kill(-pid, SIGTERM);
            }
            if (!exited && r.cancelled && !killed && now - term_at > std::chrono::seconds(3)) {
                killed = true;
                ::kill(-pid, SIGKILL);
            }
            if (!exited && ::waitpid(pid, &status, WNOHANG) == pid) exited = true, exit_at = now;
            if (exited && fds[0] < 0 && fds[1] < 0) break;
            if (exited && now - exit_at > std::chrono::seconds(2)) {
                // Exited, but something it started still holds the pipes: that goes too.
                ::kill(-pid, SIGKILL);
                break;
            }
        }
    } catch (...) {  // on_line threw: the child must not outlive the job
        ::kill(-pid, SIGKILL);
        if (!exited) ::waitpid(pid, &status, 0);
        for (int fd : fds)
            if (fd >= 0) ::close(fd);
        throw;
    }
    for (int fd : fds)
        if (fd >= 0) ::close(fd);
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    return r;
}

}  // namespace mograph::server
