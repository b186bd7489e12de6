// Running another program from the server (the --mpi hand-off of graph builds) without a shell:
// the command is split into words here and started with fork + execv, so nothing in it or in the
// arguments is ever interpreted by /bin/sh.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace mograph::server {

// Words as a shell splits plain words: blanks separate them, '...' and "..." quote (backslash
// escapes inside "..." and outside quotes). No variables, globs, pipes or redirections: such
// characters are part of the words. InputError naming `what` for an unterminated quote or no word.
std::vector<std::string> split_command_words(const std::string& line, const std::string& what);

// The program a command's first word names: itself when it holds a '/', else the first
// executable of that name on $PATH. InputError naming `what` when there is none.
std::string find_program(const std::string& word, const std::string& what);

struct ChildResult {
    int exit_code = -1;      // when it exited; -1 when killed by a signal
    int signal = 0;          // the signal that killed it, else 0
    bool cancelled = false;  // stopped because `cancelled` said so
    std::string stderr_tail; // the last 64 KiB it wrote to stderr
    std::string describe() const;  // "exited with code 2", "killed by signal 9 (Killed)"
};

// Runs `argv` (argv[0] as find_program resolved it) in a process group of its own, stdin from
// /dev/null, none of the server's other descriptors. Each line of its stdout goes to `on_line`
// (on this thread). `cancelled` is asked every 100 ms: when it says true, the group gets SIGTERM
// and, 3 s later, SIGKILL. The child also gets SIGTERM if the server dies (PR_SET_PDEATHSIG), so
// a killed server leaves no build running. Returns once the child has exited.
ChildResult run_child(const std::vector<std::string>& argv, const std::function<void(const std::string&)>& on_line,
                      const std::function<bool()>& cancelled);

}  // namespace mograph::server
