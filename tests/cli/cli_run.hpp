// Runs a shell command line for the CLI tests and returns what it printed on stdout.
#pragma once
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace mograph::test {

// The command's stdout (append "2>&1" to the command to read its errors too); exit code in *code.
inline std::string run_command(const std::string& cmd, int* code) {
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
    int st = pclose(p);
    *code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return out;
}

}  // namespace mograph::test
