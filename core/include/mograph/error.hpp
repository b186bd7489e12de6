// Errors a user can act on. Parsers throw ParseError with the file and the line (text formats)
// or the byte offset (binary formats); everything else that rejects bad input throws InputError.
#pragma once
#include <new>
#include <stdexcept>
#include <string>

namespace mograph {

// Bad parameters or data that is not a file (empty motion, unknown id, malformed schedule ...).
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct ParseError : InputError {
    std::string file;     // name as the user gave it ("<memory>" when bytes came from nowhere)
    long line = 0;        // 1-based; 0 when not known or not a text format
    long offset = -1;     // byte offset for binary formats; -1 when not used
    std::string reason;   // the sentence without the location

    ParseError(std::string file_, long line_, std::string reason_)
        : InputError(format(file_, line_, -1, reason_)), file(std::move(file_)), line(line_),
          reason(std::move(reason_)) {}
    ParseError(std::string file_, long line_, long offset_, std::string reason_)
        : InputError(format(file_, line_, offset_, reason_)), file(std::move(file_)), line(line_),
          offset(offset_), reason(std::move(reason_)) {}

    // "walk.bvh:12: expected a number, got 'abc'" or "run.c3d: byte 512: ..."
    static std::string format(const std::string& f, long line, long offset, const std::string& r) {
        std::string s = f;
        if (line > 0) s += ":" + std::to_string(line);
        if (offset >= 0) s += ": byte " + std::to_string(offset);
        return s + ": " + r;
    }
};

// A standard-library exception caught at the edge of a stage (loading a file, building a graph,
// training), re-thrown with the input and the stage named: "walk.c3d: graph build: ...". Not an
// InputError: the input passed every check, so this is a failure of ours (exit code 1).
struct StageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Runs f() and returns what it returns. InputError (which already names its file) and StageError
// pass through; any other std::exception becomes StageError("<input>: <stage>: <what>"), and
// std::bad_alloc reads "out of memory".
template <class F>
decltype(auto) in_stage(const std::string& input, const char* stage, F&& f) {
    try {
        return f();
    } catch (const InputError&) {
        throw;
    } catch (const StageError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw StageError(input + ": " + stage + ": out of memory");
    } catch (const std::exception& e) {
        throw StageError(input + ": " + stage + ": " + e.what());
    }
}

}  // namespace mograph
