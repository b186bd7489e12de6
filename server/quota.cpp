#include "quota.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "http_error.hpp"

using nlohmann::json;

namespace mograph::server {

constexpr double kPersistEvery = 60;  // s: how often a fetch rewrites the file's time at most

static double now_epoch() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

static const char* noun(const std::string& kind) {
    return kind == "motions" ? "upload" : kind == "graphs" ? "graph" : "policy";
}

Quota::Quota(Store& store, QuotaOptions options, std::function<void(const std::string&, const std::string&)> on_evict)
    : store_(store), opt_(options), on_evict_(std::move(on_evict)) {}

// The file whose time records an artifact's last use: the upload, the graph's summary, the policy.
static std::string marker_file(const std::string& kind, const std::string& id) {
    return kind == "motions" ? id + ".upload" : id + ".json";
}

void Quota::rebuild() {
    if (!active()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    artifacts_.clear();
    dependents_.clear();
    bytes_ = uploads_ = 0;
    std::map<Key, Artifact> found;
    for (const auto& [name, info] : store_.entries("motions")) {
        if (name.size() != 23 || name.substr(16) != ".upload") continue;
        Artifact a{"motions", name.substr(0, 16), "", info.bytes, info.mtime, info.mtime};
        auto head = store_.read_head("motions", name, 4096);  // the metadata line names an AMC's ASF
        json meta = head ? json::parse(head->substr(0, head->find('\n')), nullptr, false) : json();
        if (meta.is_object() && meta.value("skeleton", "").rfind("upload:", 0) == 0)
            a.owner = key("motions", meta["skeleton"].get<std::string>().substr(7));
        found[key(a.kind, a.id)] = a;
    }
    for (const auto& [name, info] : store_.entries("graphs")) {
        if (name.size() < 18 || name[16] != '.') continue;
        Artifact& a = found[key("graphs", name.substr(0, 16))];
        a.kind = "graphs", a.id = name.substr(0, 16);
        a.bytes += info.bytes;
        if (name.substr(16) == ".json") a.last_use = a.persisted_use = info.mtime;
    }
    for (auto it = found.begin(); it != found.end();)  // parts of graphs without their summary
        it = it->second.kind == "graphs" && it->second.last_use == 0 ? found.erase(it) : std::next(it);
    for (const auto& [name, info] : store_.entries("policies")) {
        if (name.size() != 21 || name.substr(16) != ".json") continue;
        Artifact a{"policies", name.substr(0, 16), "", info.bytes, info.mtime, info.mtime};
        auto bytes = store_.read("policies", name);
        json p = bytes ? json::parse(*bytes, nullptr, false) : json();
        if (p.is_object() && p.contains("graph") && p["graph"].is_string()) a.owner = key("graphs", p["graph"]);
        found[key(a.kind, a.id)] = a;
    }
    for (auto& [k, a] : found) {
        if (!a.owner.empty() && !found.count(a.owner)) a.owner.clear();
        if (!a.owner.empty()) dependents_[a.owner].insert(k);
        bytes_ += a.bytes;
        uploads_ += a.kind == "motions";
    }
    artifacts_ = std::move(found);
}

void Quota::touch(const std::string& kind, const std::string& id) {
    if (!active()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = artifacts_.find(key(kind, id));
    if (it == artifacts_.end()) return;
    Artifact& a = it->second;
    a.last_use = now_epoch();
    if (a.last_use - a.persisted_use > kPersistEvery) {
        store_.touch(kind, marker_file(kind, id));
        a.persisted_use = a.last_use;
    }
}

Quota::Pin Quota::pin(const std::vector<ArtifactRef>& refs) {
    if (!active() || refs.empty()) return nullptr;
    std::vector<Key> keys;
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& r : refs) {
        keys.push_back(key(r.kind, r.id));
        ++pins_[keys.back()];
    }
    return Pin(static_cast<void*>(this), [this, keys](void*) {
        std::lock_guard<std::mutex> l(mutex_);
        for (const auto& k : keys)
            if (--pins_[k] <= 0) pins_.erase(k);
    });
}

bool Quota::removable_locked(const Key& k) const {
    if (pins_.count(k) || writing_.count(k)) return false;
    auto d = dependents_.find(k);
    if (d != dependents_.end())
        for (const auto& dep : d->second)
            if (!removable_locked(dep)) return false;
    return true;
}

// k and everything that needs it, those that need others first (the order they are removed in).
std::vector<Quota::Key> Quota::with_dependents_locked(const Key& k) const {
    std::vector<Key> out;
    auto d = dependents_.find(k);
    if (d != dependents_.end())
        for (const auto& dep : d->second)
            for (auto& x : with_dependents_locked(dep)) out.push_back(std::move(x));
    out.push_back(k);
    return out;
}

// What to remove, least recently used first, for `bytes` more (and one more upload). Empty with
// `why` set when the unpinned artifacts are not enough: then nothing is removed at all.
std::vector<Quota::Key> Quota::plan_locked(uint64_t bytes, bool upload, std::string& why) const {
    why.clear();
    const std::string what = upload ? "the upload" : "the new artifact";
    if (opt_.max_bytes && bytes > opt_.max_bytes) {
        why = what + " (" + std::to_string(bytes) + " bytes) is larger than the whole store (--store-max-bytes " +
              std::to_string(opt_.max_bytes) + ")";
        return {};
    }
    auto over = [](uint64_t have, uint64_t add, uint64_t max) { return max && have + add > max ? have + add - max : 0; };
    uint64_t need_bytes = over(bytes_ + reserved_bytes_, bytes, opt_.max_bytes);
    uint64_t need_uploads = upload ? over(uploads_ + reserved_uploads_, 1, opt_.max_uploads) : 0;
    std::vector<std::pair<double, Key>> order;
    for (const auto& [k, a] : artifacts_) order.emplace_back(a.last_use, k);
    std::sort(order.begin(), order.end());
    std::vector<Key> victims;
    std::set<Key> chosen;
    uint64_t freed_bytes = 0, freed_uploads = 0;
    for (const auto& [use, k] : order) {
        if (freed_bytes >= need_bytes && freed_uploads >= need_uploads) break;
        const bool is_upload = artifacts_.at(k).kind == "motions";
        if (chosen.count(k) || (freed_bytes >= need_bytes && !is_upload) || !removable_locked(k)) continue;
        for (const auto& v : with_dependents_locked(k)) {
            if (!chosen.insert(v).second) continue;
            victims.push_back(v);
            freed_bytes += artifacts_.at(v).bytes;
            freed_uploads += artifacts_.at(v).kind == "motions";
        }
    }
    if (freed_bytes >= need_bytes && freed_uploads >= need_uploads) return victims;
    if (need_uploads > freed_uploads)
        why = "the store holds its limit of " + std::to_string(opt_.max_uploads) + " uploads (--uploads-max) and every one is in use by a queued or running job";
    else
        why = "the store is full (" + std::to_string(bytes_ + reserved_bytes_) + " of " + std::to_string(opt_.max_bytes) +
              " bytes, --store-max-bytes) and what is left is in use by queued or running jobs: " + what + " needs " +
              std::to_string(bytes) + " bytes";
    return {};
}

std::vector<std::string> Quota::files_locked(const Artifact& a) const {
    if (a.kind != "graphs") return {marker_file(a.kind, a.id)};
    std::vector<std::string> files = {a.id + ".json"};  // the commit marker goes first
    for (const auto& [name, info] : store_.entries("graphs"))
        if (name.size() > 17 && name.compare(0, 17, a.id + ".") == 0 && name != a.id + ".json") files.push_back(name);
    return files;
}

void Quota::remove_locked(const Key& k) {
    auto it = artifacts_.find(k);
    if (it == artifacts_.end()) return;
    const Artifact a = it->second;
    for (const auto& f : files_locked(a)) store_.remove(a.kind, f);
    bytes_ -= std::min(bytes_, a.bytes);
    uploads_ -= a.kind == "motions" && uploads_ > 0;
    if (!a.owner.empty()) dependents_[a.owner].erase(k);
    dependents_.erase(k);
    artifacts_.erase(it);
    ++evicted_;
    // A line in the log, so that an operator (and scripts/soak) can tell removed from lost.
    std::fprintf(stderr, "mograph-server: removed %s %s (%llu bytes, least recently used) to make room\n", noun(a.kind),
                 a.id.c_str(), static_cast<unsigned long long>(a.bytes));
    std::fflush(stderr);
    if (on_evict_) on_evict_(a.kind, a.id);
}

Quota::Reservation Quota::reserve(const ArtifactRef& ref, uint64_t bytes) {
    Reservation r;
    if (!active()) return r;
    const bool upload = ref.kind == "motions";
    std::lock_guard<std::mutex> lock(mutex_);
    std::string why;
    std::vector<Key> victims = plan_locked(bytes, upload, why);
    if (!why.empty()) throw HttpError(507, "insufficient storage: " + why);
    for (const auto& v : victims) remove_locked(v);
    reserved_bytes_ += bytes;
    reserved_uploads_ += upload;
    ++writing_[key(ref.kind, ref.id)];
    r.quota_ = this;
    r.ref_ = ref;
    r.bytes_ = bytes;
    return r;
}

void Quota::check_room(const std::string& kind) {
    if (!active()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    std::string why;
    plan_locked(1, kind == "motions", why);
    if (!why.empty()) throw HttpError(507, "insufficient storage: " + why);
}

void Quota::release(const ArtifactRef& ref, uint64_t bytes, bool committed, const ArtifactRef& owner) {
    const bool upload = ref.kind == "motions";
    const Key k = key(ref.kind, ref.id);
    std::lock_guard<std::mutex> lock(mutex_);
    reserved_bytes_ -= std::min(reserved_bytes_, bytes);
    reserved_uploads_ -= upload && reserved_uploads_ > 0;
    if (--writing_[k] <= 0) writing_.erase(k);
    if (!committed) return;
    auto [it, fresh] = artifacts_.try_emplace(k);
    Artifact& a = it->second;
    if (!fresh) bytes_ -= std::min(bytes_, a.bytes);  // written again (a retried build)
    a.kind = ref.kind, a.id = ref.id, a.bytes = bytes;
    a.last_use = a.persisted_use = now_epoch();
    if (!owner.id.empty() && artifacts_.count(key(owner.kind, owner.id))) {
        a.owner = key(owner.kind, owner.id);
        dependents_[a.owner].insert(k);
    }
    bytes_ += bytes;
    uploads_ += fresh && upload;
}

Quota::Reservation::Reservation(Reservation&& o) noexcept : quota_(o.quota_), ref_(std::move(o.ref_)), bytes_(o.bytes_) {
    o.quota_ = nullptr;
}

Quota::Reservation::~Reservation() {
    if (quota_) quota_->release(ref_, bytes_, false, {});
}

void Quota::Reservation::commit(const ArtifactRef& owner) {
    if (!quota_) return;
    quota_->release(ref_, bytes_, true, owner);
    quota_ = nullptr;
}

json Quota::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {{"bytes", bytes_}, {"max_bytes", opt_.max_bytes}, {"uploads", uploads_},
            {"max_uploads", opt_.max_uploads}, {"evicted", evicted_}};
}

uint64_t Quota::bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bytes_;
}

uint64_t Quota::evicted() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return evicted_;
}

}  // namespace mograph::server
