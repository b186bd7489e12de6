#include "store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "mograph/error.hpp"
#include "mograph/file_io.hpp"

namespace fs = std::filesystem;

namespace mograph::server {

static const char* const kKinds[] = {"motions", "graphs", "policies"};

bool valid_artifact_name(const std::string& name) {
    if (name.empty() || name.size() > 200 || name[0] == '.') return false;
    if (name.find(".tmp.") != std::string::npos) return false;
    for (char c : name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) return false;
    return true;
}

static bool valid_kind(const std::string& kind) {
    for (const char* k : kKinds)
        if (kind == k) return true;
    return false;
}

Store::Store(std::string root, bool read_only) : root_(std::move(root)), read_only_(read_only) {
    std::error_code ec;
    for (const char* k : kKinds) {
        if (read_only_) continue;
        fs::create_directories(fs::path(root_) / k, ec);
        if (ec) throw InputError("cannot create the store folder " + (fs::path(root_) / k).string() + ": " + ec.message());
    }
    scan();
}

std::string Store::path(const std::string& kind, const std::string& name) const {
    if (!valid_kind(kind) || !valid_artifact_name(name)) throw InputError("bad artifact name: " + kind + "/" + name);
    return (fs::path(root_) / kind / name).string();
}

// The index is whatever complete files the folder holds. Temp files are what a killed writer
// left behind (write_file_atomic names them "<file>.tmp.<pid>"): never visible, deleted here.
void Store::scan() {
    std::lock_guard<std::mutex> lock(mutex_);
    index_.clear();
    stray_removed_ = 0;
    for (const char* k : kKinds) {
        auto& names = index_[k];
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(fs::path(root_) / k, ec)) {
            std::string name = entry.path().filename().string();
            if (name.find(".tmp.") != std::string::npos) {
                std::error_code rm;
                if (!read_only_ && fs::remove(entry.path(), rm)) ++stray_removed_;
                continue;
            }
            if (!entry.is_regular_file() || !valid_artifact_name(name)) continue;
            struct stat st {};
            if (::stat(entry.path().c_str(), &st) != 0) continue;
            names[name] = {uint64_t(st.st_size), double(st.st_mtim.tv_sec) + 1e-9 * double(st.st_mtim.tv_nsec)};
        }
    }
    if (read_only_) return;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(fs::path(root_) / "tmp", ec)) {
        std::error_code rm;
        if (fs::remove_all(entry.path(), rm) > 0) ++stray_removed_;
    }
}

std::string Store::make_temp_dir(const std::string& prefix) {
    if (read_only_) throw InputError("the store " + root_ + " is read-only");
    const fs::path tmp = fs::path(root_) / "tmp";
    std::error_code ec;
    fs::create_directories(tmp, ec);
    std::string tmpl = (tmp / (prefix + "-XXXXXX")).string();
    if (ec || !::mkdtemp(tmpl.data()))
        throw InputError("cannot make a folder in " + tmp.string() + ": " + (ec ? ec.message() : std::string(std::strerror(errno))));
    return tmpl;
}

bool Store::has(const std::string& kind, const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_.find(kind);
    return it != index_.end() && it->second.count(name);
}

std::optional<std::string> Store::read(const std::string& kind, const std::string& name) const {
    if (!has(kind, name)) return std::nullopt;
    try {
        return read_file(path(kind, name));
    } catch (const InputError&) {
        return std::nullopt;  // removed behind our back: treat as absent
    }
}

static double now_epoch() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::optional<std::string> Store::read_head(const std::string& kind, const std::string& name, size_t max_bytes) const {
    if (!has(kind, name)) return std::nullopt;
    std::ifstream in(path(kind, name), std::ios::binary);
    if (!in) return std::nullopt;
    std::string out(max_bytes, '\0');
    in.read(out.data(), std::streamsize(max_bytes));
    out.resize(size_t(in.gcount()));
    return out;
}

void Store::write(const std::string& kind, const std::string& name, const std::string& bytes) {
    if (read_only_) throw InputError("the store " + root_ + " is read-only");
    write_file_atomic(path(kind, name), bytes);
    std::lock_guard<std::mutex> lock(mutex_);
    index_[kind][name] = {uint64_t(bytes.size()), now_epoch()};
}

std::vector<std::string> Store::list(const std::string& kind) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_.find(kind);
    if (it == index_.end()) return {};
    std::vector<std::string> out;
    for (const auto& [name, info] : it->second) out.push_back(name);
    return out;
}

std::vector<std::pair<std::string, Store::FileInfo>> Store::entries(const std::string& kind) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_.find(kind);
    if (it == index_.end()) return {};
    return {it->second.begin(), it->second.end()};
}

void Store::touch(const std::string& kind, const std::string& name) {
    if (read_only_) return;
    std::string p = path(kind, name);
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_[kind].find(name);
    if (it == index_[kind].end()) return;
    if (::utimensat(AT_FDCWD, p.c_str(), nullptr, 0) == 0) it->second.mtime = now_epoch();
}

void Store::remove(const std::string& kind, const std::string& name) {
    if (read_only_) throw InputError("the store " + root_ + " is read-only");
    std::string p = path(kind, name);
    std::lock_guard<std::mutex> lock(mutex_);
    index_[kind].erase(name);
    std::error_code ec;
    fs::remove(p, ec);
}

size_t Store::artifact_count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    size_t n = 0;
    for (const auto& [k, names] : index_) n += names.size();
    return n;
}

}  // namespace mograph::server
