#include "store.hpp"

#include <filesystem>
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

Store::Store(std::string root) : root_(std::move(root)) {
    std::error_code ec;
    for (const char* k : kKinds) {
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
                if (fs::remove(entry.path(), rm)) ++stray_removed_;
                continue;
            }
            if (entry.is_regular_file() && valid_artifact_name(name)) names.insert(name);
        }
    }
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

void Store::write(const std::string& kind, const std::string& name, const std::string& bytes) {
    write_file_atomic(path(kind, name), bytes);
    std::lock_guard<std::mutex> lock(mutex_);
    index_[kind].insert(name);
}

std::vector<std::string> Store::list(const std::string& kind) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = index_.find(kind);
    if (it == index_.end()) return {};
    return {it->second.begin(), it->second.end()};
}

void Store::remove(const std::string& kind, const std::string& name) {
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
