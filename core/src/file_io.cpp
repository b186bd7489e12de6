#include "mograph/file_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mograph/error.hpp"
#include "mograph/limits.hpp"

namespace mograph {

std::string read_file(const std::string& path) { return read_file(path, limits().max_file_bytes); }

// Reads straight into the string, sized from fstat when the file is a regular one (one
// allocation, no copy); files without a size (pipes, /proc) grow by doubling.
std::string read_file(const std::string& path, uint64_t max_bytes) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw ParseError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
    struct stat st {};
    const bool has_stat = fstat(fileno(f), &st) == 0;
    if (has_stat && S_ISDIR(st.st_mode)) {
        std::fclose(f);
        throw ParseError(path, 0, "is a folder, not a file");
    }
    auto too_large = [&] {
        std::fclose(f);
        return ParseError(path, 0, "file is larger than the limit of " + std::to_string(max_bytes) +
                                       " bytes (limits().max_file_bytes)");
    };
    // One byte past the limit shows a file over it.
    const uint64_t cap = max_bytes == UINT64_MAX ? max_bytes : max_bytes + 1;
    const uint64_t stat_size = has_stat && S_ISREG(st.st_mode) ? uint64_t(st.st_size) + 1 : uint64_t(1) << 16;
    std::string data(size_t(std::min(stat_size, cap)), '\0');
    size_t n = 0;
    for (;;) {
        if (n == data.size()) {
            if (n >= cap) throw too_large();
            data.resize(size_t(std::min<uint64_t>(uint64_t(n) * 2, cap)));
        }
        const size_t got = std::fread(&data[n], 1, data.size() - n, f);
        n += got;
        if (got == 0) break;
    }
    if (n > max_bytes) throw too_large();
    bool err = std::ferror(f);
    std::fclose(f);
    if (err) throw ParseError(path, 0, "read error");
    data.resize(n);
    return data;
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
    std::string tmp = path + ".tmp." + std::to_string(::getpid());
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw InputError("cannot write " + path + ": " + std::strerror(errno));
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (w < 0) {
            if (errno == EINTR) continue;
            int e = errno;
            ::close(fd);
            ::unlink(tmp.c_str());
            throw InputError("cannot write " + path + ": " + std::strerror(e));
        }
        done += size_t(w);
    }
    ::fsync(fd);
    ::close(fd);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        int e = errno;
        ::unlink(tmp.c_str());
        throw InputError("cannot write " + path + ": " + std::strerror(e));
    }
}

std::string base_name(const std::string& path) {
    auto p = path.find_last_of('/');
    return p == std::string::npos ? path : path.substr(p + 1);
}

}  // namespace mograph
