// Helpers for the server tests: temp folders, an in-process server on a free port, raw HTTP
// requests (for paths an HTTP client library would clean up), spawning the server binary.
#pragma once
#include <httplib.h>
#undef _res

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "app.hpp"
#include "test_support.hpp"

namespace mograph::test {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        std::string tmpl = (std::filesystem::temp_directory_path() / "mograph-server-test-XXXXXX").string();
        path = ::mkdtemp(tmpl.data());
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string str() const { return path.string(); }
};

inline void write_text(const std::filesystem::path& p, const std::string& s) {
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << s;
}

inline std::string read_file_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline nlohmann::json body_json(const httplib::Result& r) {
    if (!r) return nlohmann::json();
    return nlohmann::json::parse(r->body, nullptr, false);
}

// An in-process server on a free loopback port.
struct LocalServer {
    std::unique_ptr<server::HttpServer> srv;
    int port = 0;
    explicit LocalServer(server::ServerOptions o) {
        o.host = "127.0.0.1";
        o.port = 0;
        srv = std::make_unique<server::HttpServer>(o);
        port = srv->start();
    }
    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port);
        c.set_connection_timeout(5);
        c.set_read_timeout(60);
        return c;
    }
};

struct RawResponse {
    int status = 0;
    std::string head, body;
};

// A loopback TCP connection, from `source` (any 127.x address: another "client" for the
// per-address limits) when given; -1 on failure. Reads time out after `timeout_s`.
inline int connect_loopback(int port, const std::string& source = "", int timeout_s = 10) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (!source.empty()) {
        sockaddr_in s{};
        s.sin_family = AF_INET;
        ::inet_pton(AF_INET, source.c_str(), &s.sin_addr);
        if (::bind(fd, reinterpret_cast<sockaddr*>(&s), sizeof s) != 0) { ::close(fd); return -1; }
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) { ::close(fd); return -1; }
    timeval tv{timeout_s, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    return fd;
}

inline std::string read_to_close(int fd) {
    std::string all;
    char buf[65536];
    ssize_t n;
    while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) all.append(buf, size_t(n));
    return all;
}

// Splits "HTTP/1.1 <status> ...<head>\r\n\r\n<body>" (one reply, read to the end).
inline RawResponse parse_raw(const std::string& all) {
    RawResponse out;
    auto end = all.find("\r\n\r\n");
    if (all.rfind("HTTP/1.1 ", 0) != 0 || end == std::string::npos) return out;
    out.status = std::atoi(all.c_str() + 9);
    out.head = all.substr(0, end);
    out.body = all.substr(end + 4);
    return out;
}

// Sends `bytes` as they are (a whole request, or several) and reads until the server closes.
inline std::string raw_exchange(int port, const std::string& bytes, const std::string& source = "") {
    int fd = connect_loopback(port, source);
    if (fd < 0) return "";
    ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    std::string all = read_to_close(fd);
    ::close(fd);
    return all;
}

// One request written byte for byte (the target is sent exactly as given).
inline RawResponse raw_request(int port, const std::string& method, const std::string& target) {
    RawResponse out;
    int fd = connect_loopback(port);
    if (fd < 0) return out;
    std::string req = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    std::string all = read_to_close(fd);
    ::close(fd);
    auto end = all.find("\r\n\r\n");
    if (all.rfind("HTTP/1.1 ", 0) != 0 || end == std::string::npos) return out;
    out.status = std::atoi(all.c_str() + 9);
    out.head = all.substr(0, end);
    out.body = all.substr(end + 4);
    return out;
}

// The mograph-server binary as a child process; its first stdout line gives the port.
struct SpawnedServer {
    pid_t pid = -1;
    int port = 0;
    std::string first_line;
    FILE* out = nullptr;
    // env: variables set for the server only; stderr_file: where its stderr goes ("" = ours).
    SpawnedServer(const std::vector<std::string>& args, const std::vector<std::pair<std::string, std::string>>& env = {},
                  const std::string& stderr_file = "") {
        int p[2];
        if (::pipe(p) != 0) return;
        pid = ::fork();
        if (pid == 0) {
            ::dup2(p[1], 1);
            ::close(p[0]);
            ::close(p[1]);
            for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
            if (!stderr_file.empty()) {
                FILE* e = std::fopen(stderr_file.c_str(), "w");
                if (e) ::dup2(::fileno(e), 2);
            }
            std::vector<char*> argv;
            std::string bin = MOGRAPH_SERVER_BIN;
            argv.push_back(bin.data());
            std::vector<std::string> copy = args;
            for (auto& s : copy) argv.push_back(s.data());
            argv.push_back(nullptr);
            ::execv(bin.c_str(), argv.data());
            std::_Exit(127);
        }
        ::close(p[1]);
        out = ::fdopen(p[0], "r");
        char line[512];
        if (std::fgets(line, sizeof line, out)) {  // "serving on http://127.0.0.1:PORT/"
            first_line = line;
            std::string s = line;
            auto c = s.rfind(':');
            if (s.rfind("serving on http://", 0) == 0 && c != std::string::npos) port = std::atoi(s.c_str() + c + 1);
        }
    }
    // Everything the server printed after its first line, once it has exited (after kill9()).
    std::string rest_of_stdout() {
        std::string all;
        char buf[4096];
        size_t n;
        while (out && (n = std::fread(buf, 1, sizeof buf, out)) > 0) all.append(buf, n);
        return all;
    }
    // For a server that exits by itself (refused its arguments): its exit code.
    int wait_exit() {
        int st = 0;
        if (pid > 0) ::waitpid(pid, &st, 0);
        pid = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    }
    void kill9() {
        if (pid > 0) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, nullptr, 0);
            pid = -1;
        }
    }
    ~SpawnedServer() {
        if (pid > 0) {
            ::kill(pid, SIGTERM);
            ::waitpid(pid, nullptr, 0);
        }
        if (out) std::fclose(out);
    }
    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port);
        c.set_connection_timeout(5);
        c.set_read_timeout(60);
        return c;
    }
};

// Polls GET /api/jobs/{id} until done or failed (or the deadline); returns the last status.
inline nlohmann::json wait_job(httplib::Client& c, const std::string& id, double seconds = 120) {
    auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    nlohmann::json st;
    while (std::chrono::steady_clock::now() < until) {
        st = body_json(c.Get(("/api/jobs/" + id).c_str()));
        if (st.is_object() && (st.value("state", "") == "done" || st.value("state", "") == "failed")) return st;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return st;
}

}  // namespace mograph::test
