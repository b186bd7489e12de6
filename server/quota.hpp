// Limits on the store: its bytes (--store-max-bytes) and its number of uploads (--uploads-max).
// An artifact is one upload, one graph (all its files) or one policy. Before a new one is
// written, room is made by removing the artifacts used least recently (last written or fetched:
// LRU), never one that a queued or running job needs (it is pinned) nor one being written.
// Removing a graph removes its policies, removing an uploaded ASF its AMCs (they are useless
// without it). When the pinned and new artifacts alone exceed a limit nothing is removed and
// the answer is 507 (HttpError). Last use survives restarts as the files' modification times.
// With both limits 0 (the default) nothing is ever removed and nothing is touched on disk.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "store.hpp"

namespace mograph::server {

struct QuotaOptions {
    uint64_t max_bytes = 0;    // 0 = no limit
    uint64_t max_uploads = 0;  // 0 = no limit
};

// "motions" + upload hex id, "graphs" + graph id, "policies" + policy id.
struct ArtifactRef {
    std::string kind, id;
};

class Quota {
public:
    // on_evict(kind, id) runs after an artifact's files are gone (the App drops its caches).
    Quota(Store& store, QuotaOptions options, std::function<void(const std::string&, const std::string&)> on_evict);

    bool active() const { return opt_.max_bytes > 0 || opt_.max_uploads > 0; }
    // Reads every artifact's size, last use and owner from the store (at start).
    void rebuild();

    // A fetch: the artifact becomes the most recently used.
    void touch(const std::string& kind, const std::string& id);

    // While the returned handle lives, these artifacts (and those they need) are never removed.
    using Pin = std::shared_ptr<void>;
    Pin pin(const std::vector<ArtifactRef>& refs);

    // Room for a new artifact of `bytes` (and one more upload for kind "motions"), made now by
    // removing unpinned artifacts, least recently used first; HttpError 507 when it cannot be
    // made. The room is held until commit() records the artifact (owner: the graph of a policy,
    // the ASF of an AMC, "" for none) or the reservation is dropped.
    class Reservation {
    public:
        Reservation() = default;
        Reservation(Reservation&& o) noexcept;
        Reservation& operator=(Reservation&&) = delete;
        ~Reservation();
        void commit(const ArtifactRef& owner = {});

    private:
        friend class Quota;
        Quota* quota_ = nullptr;
        ArtifactRef ref_;
        uint64_t bytes_ = 0;
    };
    Reservation reserve(const ArtifactRef& ref, uint64_t bytes);
    // Before a job starts whose size is not known yet: 507 when the store is full and nothing
    // could be removed. (The job reserves its real size when it has its files.)
    void check_room(const std::string& kind);

    // For /api/health: {bytes, max_bytes, uploads, max_uploads, evicted}.
    nlohmann::json status() const;
    uint64_t bytes() const;
    uint64_t evicted() const;

private:
    struct Artifact {
        std::string kind, id, owner;  // owner: key of the artifact it needs ("" = none)
        uint64_t bytes = 0;
        double last_use = 0;           // seconds since the epoch
        double persisted_use = 0;      // the file time on disk (touched at most once a minute)
    };
    using Key = std::string;  // kind + "/" + id
    static Key key(const std::string& kind, const std::string& id) { return kind + "/" + id; }

    bool removable_locked(const Key& k) const;
    std::vector<Key> with_dependents_locked(const Key& k) const;
    std::vector<Key> plan_locked(uint64_t bytes, bool upload, std::string& why) const;
    void remove_locked(const Key& k);
    std::vector<std::string> files_locked(const Artifact& a) const;
    void release(const ArtifactRef& ref, uint64_t bytes, bool committed, const ArtifactRef& owner);

    Store& store_;
    QuotaOptions opt_;
    std::function<void(const std::string&, const std::string&)> on_evict_;
    mutable std::mutex mutex_;
    std::map<Key, Artifact> artifacts_;
    std::map<Key, std::set<Key>> dependents_;  // owner -> artifacts that need it
    std::map<Key, int> pins_;
    std::map<Key, int> writing_;               // reserved, not yet committed
    uint64_t bytes_ = 0, uploads_ = 0, reserved_bytes_ = 0, reserved_uploads_ = 0, evicted_ = 0;
};

}  // namespace mograph::server
