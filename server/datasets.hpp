// What a graph can be built from: the built-in walker, the files of the server's data folder
// (each BVH, each C3D, each ASF with its AMCs, each AMC with its ASF) and uploaded files.
// Every dataset has a content hash over its bytes, which the graph's content id is made of.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mograph/motion.hpp"
#include "mograph/motion_io.hpp"
#include "quota.hpp"
#include "store.hpp"

namespace mograph::server {

// Dataset ids: "walker"; "data:<path under the data folder>" ("data:cmu/bvh/07_01.bvh",
// "data:cmu/asf_amc/16.asf" = the ASF with all its AMCs, "data:cmu/asf_amc/16_17.amc" = one AMC
// with its ASF); "upload:<16 hex>" for uploads.
struct DatasetInput {
    std::string id;
    std::string content_hash;               // 16 hex digits over names + bytes
    std::vector<NamedBytes> files;          // for the loader (ASF before its AMCs); empty for the walker
    bool walker = false;
};

struct UploadResult {
    std::string id;
    bool created = false;                   // false: the same bytes were uploaded before
    nlohmann::json info;                    // {id, name, format, motions: [...]}
};

class Datasets {
public:
    // quota: makes room for uploads (nullptr: no limits).
    Datasets(std::string data_dir, Store& store, Quota* quota = nullptr);

    // {datasets: [...]} grouped: builtin walker, data files, uploads.
    nlohmann::json list_json();
    // Throws NotFound (unknown id) or ParseError/InputError (unreadable file).
    DatasetInput resolve(const std::string& id);
    // The same dataset's content hash without keeping its bytes (cached by file size and mtime).
    std::string content_hash(const std::string& id);
    // Parses the bytes (ParseError -> the caller answers 422) and stores them. `skeleton`: an
    // uploaded ASF's id, required for an AMC. A full store: HttpError 507 (quota.hpp).
    UploadResult upload(const std::string& name, std::string bytes, const std::string& skeleton);

private:
    struct DataEntry {
        std::string id, format;
        std::vector<std::string> rel_paths;  // ASF first
        std::vector<std::string> amcs;       // group: the AMC ids it contains
        bool listed = true;                  // false: one AMC, listed inside its ASF group
    };
    void scan_data_dir();
    std::string hash_files(const std::vector<NamedBytes>& files) const;
    std::optional<DatasetInput> resolve_upload(const std::string& id);

    std::string data_dir_;
    Store& store_;
    Quota* quota_;
    std::mutex mutex_;
    std::map<std::string, DataEntry> data_;          // id -> entry
    std::string walker_hash_;
    // Content hash cache for data files: (path, size, mtime) -> hash.
    std::map<std::string, std::pair<std::string, std::string>> hash_cache_;
};

// Thrown for ids nobody knows; routes answer 404.
struct NotFound : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// FNV-1a over a motion's skeleton and poses: the walker's content hash (it has no file bytes).
std::string hash_motion(const Motion& m);

}  // namespace mograph::server
