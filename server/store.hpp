// The server's on-disk store: one folder, one file per artifact, every file written atomically
// (core write_file_atomic: temp file, fsync, rename). The index is rebuilt from the folder at
// start; stray temp files (a build killed mid-write) are deleted, so a crash or kill -9 never
// leaves a half-written artifact visible.
//
// Layout: <root>/<kind>/<id>.<ext>, e.g. graphs/3f...a1.graph, policies/9c...02.json; and
// <root>/tmp/, folders of builds in progress (make_temp_dir).
//
// A read-only store (mograph-server --read-only) changes nothing on disk: it creates no folder,
// leaves stray files where they are (still invisible) and refuses writes.
#pragma once
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace mograph::server {

class Store {
public:
    // Creates the folder when missing. Throws InputError when it cannot.
    explicit Store(std::string root, bool read_only = false);

    const std::string& root() const { return root_; }

    // kind: a sub-folder ("motions", "graphs", ...); name: "<id>.<ext>" (letters, digits, '.', '-', '_').
    bool has(const std::string& kind, const std::string& name) const;
    std::optional<std::string> read(const std::string& kind, const std::string& name) const;
    // The first max_bytes of the file (an upload's metadata line) without reading it all.
    std::optional<std::string> read_head(const std::string& kind, const std::string& name, size_t max_bytes) const;
    // Atomic: readers see the old file or the whole new one. Throws InputError on failure.
    void write(const std::string& kind, const std::string& name, const std::string& bytes);
    std::vector<std::string> list(const std::string& kind) const;  // names, sorted
    void remove(const std::string& kind, const std::string& name);

    struct FileInfo {
        uint64_t bytes = 0;
        double mtime = 0;  // seconds since the epoch: when written, or last touched
    };
    std::vector<std::pair<std::string, FileInfo>> entries(const std::string& kind) const;  // sorted by name
    // Sets the file's modification time to now (the quota's record of its last use, kept across
    // restarts). No-op for a missing file or a read-only store.
    void touch(const std::string& kind, const std::string& name);
    bool read_only() const { return read_only_; }
    // A new empty folder of its own under <root>/tmp/ (the job folder of a build handed to
    // another process), made on first use; the caller removes it. What tmp/ holds at start was
    // left by a killed server: removed by the scan (counted as stray files).
    std::string make_temp_dir(const std::string& prefix);

    // What the last scan found and removed (for logs and tests).
    int stray_files_removed() const { return stray_removed_; }
    size_t artifact_count() const;

private:
    std::string path(const std::string& kind, const std::string& name) const;
    void scan();

    std::string root_;
    mutable std::mutex mutex_;
    std::map<std::string, std::map<std::string, FileInfo>> index_;  // kind -> name -> size, time
    int stray_removed_ = 0;
    bool read_only_ = false;
};

// True for a name the store accepts (no separators, no "..", not empty, not a temp name).
bool valid_artifact_name(const std::string& name);

}  // namespace mograph::server
