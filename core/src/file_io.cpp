#include "mograph/file_io.hpp"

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

std::string read_file(const std::string& path, uint64_t max_bytes) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw ParseError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
    struct stat st {};
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        std::fclose(f);
        throw ParseError(path, 0, "is a folder, not a file");
    }
    std::string data;
    char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
        if (data.size() + n > max_bytes) {
            std::fclose(f);
            throw ParseError(path, 0, "file is larger than the limit of " + std::to_string(max_bytes) +
                                      " bytes (limits().max_file_bytes)");
        }
        data.append(buf, n);
    }
    bool err = std::ferror(f);
    std::fclose(f);
    if (err) throw ParseError(path, 0, "read error");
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
