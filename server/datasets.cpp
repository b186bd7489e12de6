#include "datasets.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>

#include "mograph/json_text.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/hash.hpp"
#include "mograph/synthetic.hpp"

namespace fs = std::filesystem;

namespace mograph::server {

std::string hash_motion(const Motion& m) {
    Hasher h;
    h.text("motion").text(m.name).text(m.format).value(m.fps);
    for (const auto& j : m.skeleton.joints) {
        h.text(j.name).value(j.parent).value(j.offset.x()).value(j.offset.y()).value(j.offset.z());
        h.value(j.end_site);
    }
    for (const auto& p : m.root_position) h.value(p.x()).value(p.y()).value(p.z());
    for (const auto& q : m.rotation) h.value(q.w()).value(q.x()).value(q.y()).value(q.z());
    for (const auto& t : m.translation) h.value(t.x()).value(t.y()).value(t.z());
    return h.hex();
}

Datasets::Datasets(std::string data_dir, Store& store, Quota* quota)
    : data_dir_(std::move(data_dir)), store_(store), quota_(quota) {
    walker_hash_ = hash_motion(make_walker());
    scan_data_dir();
}

// Each BVH and C3D stands alone; an AMC belongs to the ASF in its folder whose stem prefixes its
// own ("16_17.amc" -> "16.asf", the CMU naming), or to the folder's only ASF.
void Datasets::scan_data_dir() {
    data_.clear();
    if (data_dir_.empty() || !fs::is_directory(data_dir_)) return;
    std::map<std::string, std::vector<std::string>> asf_by_dir, amc_by_dir;
    std::error_code ec;
    std::vector<std::string> files;
    for (auto it = fs::recursive_directory_iterator(data_dir_, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec) break;
        if (it->is_regular_file()) files.push_back(fs::relative(it->path(), data_dir_).generic_string());
        if (files.size() > 100000) break;  // a data folder, not a disk
    }
    std::sort(files.begin(), files.end());
    for (const auto& rel : files) {
        FileFormat f = detect_format(rel, {});
        std::string dir = fs::path(rel).parent_path().generic_string();
        if (f == FileFormat::Bvh || f == FileFormat::C3d)
            data_["data:" + rel] = {"data:" + rel, format_name(f), {rel}, {}};
        else if (f == FileFormat::Asf)
            asf_by_dir[dir].push_back(rel);
        else if (f == FileFormat::Amc)
            amc_by_dir[dir].push_back(rel);
    }
    for (auto& [dir, asfs] : asf_by_dir) {
        for (const auto& asf : asfs) data_["data:" + asf] = {"data:" + asf, "asf/amc", {asf}, {}};
        for (const auto& amc : amc_by_dir[dir]) {
            std::string stem = fs::path(amc).stem().string();
            const std::string* owner = asfs.size() == 1 ? &asfs[0] : nullptr;
            for (const auto& asf : asfs) {
                std::string s = fs::path(asf).stem().string();
                if (stem == s || stem.rfind(s + "_", 0) == 0) owner = &asf;
            }
            if (!owner) continue;
            auto& group = data_["data:" + *owner];
            group.rel_paths.push_back(amc);
            group.amcs.push_back("data:" + amc);
            data_["data:" + amc] = {"data:" + amc, "asf/amc", {*owner, amc}, {}, false};
        }
    }
}

std::string Datasets::hash_files(const std::vector<NamedBytes>& files) const {
    Hasher h;
    h.text("files").value(uint64_t(files.size()));
    for (const auto& f : files) h.text(f.name).text(f.bytes);
    return h.hex();
}

nlohmann::json Datasets::list_json() {
    std::lock_guard<std::mutex> lock(mutex_);
    nlohmann::json out = nlohmann::json::array();
    out.push_back({{"id", "walker"}, {"kind", "builtin"}, {"format", "synthetic"}, {"name", "walker"},
                   {"content_hash", walker_hash_}});
    for (const auto& [id, e] : data_) {
        if (!e.listed) continue;
        nlohmann::json j = {{"id", id}, {"kind", "data"}, {"format", e.format},
                            {"name", fs::path(e.rel_paths[0]).filename().string()}, {"files", e.rel_paths}};
        uint64_t bytes = 0;
        for (const auto& rel : e.rel_paths) {
            std::error_code ec;
            auto n = fs::file_size(fs::path(data_dir_) / rel, ec);
            if (!ec) bytes += n;
        }
        j["bytes"] = bytes;
        if (e.format == "asf/amc") {
            nlohmann::json motions = nlohmann::json::array();
            for (const auto& amc : e.amcs) motions.push_back({{"id", amc}, {"name", fs::path(amc.substr(5)).filename().string()}});
            j["motions"] = motions;
        }
        out.push_back(j);
    }
    for (const auto& name : store_.list("motions")) {
        if (name.size() < 8 || name.substr(name.size() - 7) != ".upload") continue;
        auto bytes = store_.read("motions", name);
        if (!bytes) continue;
        auto nl = bytes->find('\n');
        auto meta = nlohmann::json::parse(bytes->substr(0, nl), nullptr, false);
        if (meta.is_discarded()) continue;
        out.push_back(meta);
    }
    return {{"datasets", out}};
}

std::optional<DatasetInput> Datasets::resolve_upload(const std::string& id) {
    std::string hex = id.substr(7);
    if (hex.size() != 16 || hex.find_first_not_of("0123456789abcdef") != std::string::npos) return std::nullopt;
    auto bytes = store_.read("motions", hex + ".upload");
    if (!bytes) return std::nullopt;
    auto nl = bytes->find('\n');
    if (nl == std::string::npos) return std::nullopt;
    auto meta = nlohmann::json::parse(bytes->substr(0, nl), nullptr, false);
    if (meta.is_discarded()) return std::nullopt;
    DatasetInput in;
    in.id = id;
    std::string skeleton = meta.value("skeleton", "");
    if (!skeleton.empty()) {
        auto asf = resolve_upload(skeleton);
        if (!asf) return std::nullopt;
        in.files = asf->files;
    }
    in.files.push_back({meta.value("name", "upload"), bytes->substr(nl + 1)});
    in.content_hash = hash_files(in.files);
    return in;
}

DatasetInput Datasets::resolve(const std::string& id) {
    if (id == "walker") return {"walker", walker_hash_, {}, true};
    if (id.rfind("upload:", 0) == 0) {
        if (auto in = resolve_upload(id)) return *in;
        throw NotFound("unknown dataset '" + id + "'");
    }
    DataEntry e;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = data_.find(id);
        if (it == data_.end()) throw NotFound("unknown dataset '" + id + "' (GET /api/datasets lists them)");
        e = it->second;
    }
    DatasetInput in;
    in.id = id;
    for (const auto& rel : e.rel_paths) {
        // Loader names are the paths under the data folder: errors name the file, not the machine.
        std::string bytes;
        try {
            bytes = read_file((fs::path(data_dir_) / rel).string());
        } catch (const ParseError& err) {
            throw ParseError(rel, 0, err.reason);
        }
        in.files.push_back({rel, std::move(bytes)});
    }
    in.content_hash = hash_files(in.files);
    return in;
}

std::string Datasets::content_hash(const std::string& id) {
    if (id == "walker") return walker_hash_;
    if (id.rfind("upload:", 0) == 0) {
        std::string hex = id.substr(7);
        if (hex.size() == 16 && store_.has("motions", hex + ".upload") && hex.find_first_not_of("0123456789abcdef") == std::string::npos)
            return hex;  // an upload's id is the hash of its files
        throw NotFound("unknown dataset '" + id + "'");
    }
    std::string stamp;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = data_.find(id);
        if (it == data_.end()) throw NotFound("unknown dataset '" + id + "' (GET /api/datasets lists them)");
        for (const auto& rel : it->second.rel_paths) {
            struct stat st {};
            if (::stat((fs::path(data_dir_) / rel).c_str(), &st) != 0) throw ParseError(rel, 0, "cannot open file");
            stamp += rel + ":" + std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) + "." +
                     std::to_string(st.st_mtim.tv_nsec) + ";";
        }
        auto c = hash_cache_.find(id);
        if (c != hash_cache_.end() && c->second.first == stamp) return c->second.second;
    }
    std::string hash = resolve(id).content_hash;
    std::lock_guard<std::mutex> lock(mutex_);
    hash_cache_[id] = {stamp, hash};
    return hash;
}

static std::string clean_name(const std::string& name) {
    std::string b = base_name(name);
    std::string out;
    for (unsigned char c : b)
        if (c >= 0x20 && c != 0x7f && c != '\\') out += char(c);
    if (out.size() > 120) out = out.substr(out.size() - 120);
    return out.empty() ? "upload" : out;
}

UploadResult Datasets::upload(const std::string& raw_name, std::string bytes, const std::string& skeleton) {
    std::string name = clean_name(raw_name);
    FileFormat format = detect_format(name, bytes);
    if (format == FileFormat::Unknown)
        throw ParseError(name, 0, "unknown file format (expected BVH, C3D, ASF or AMC)");
    std::vector<NamedBytes> files;
    Quota::Pin pin;  // an AMC's ASF stays while the AMC is stored (room is made for it)
    if (format == FileFormat::Amc && quota_ && skeleton.rfind("upload:", 0) == 0) pin = quota_->pin({{"motions", skeleton.substr(7)}});
    if (format == FileFormat::Amc) {
        if (skeleton.empty())
            throw InputError("an AMC file needs its skeleton: upload the ASF first and pass ?skeleton=<its id>");
        auto asf = resolve_upload(skeleton);
        if (!asf || asf->files.size() != 1 || detect_format(asf->files[0].name, asf->files[0].bytes) != FileFormat::Asf)
            throw NotFound("unknown ASF upload '" + skeleton + "'");
        files = asf->files;
    }
    files.push_back({name, bytes});
    // Parse now so that bad data is refused at the door (422 with the ParseError text).
    auto loaded = load_files_from_bytes(files);
    nlohmann::json motions = nlohmann::json::array();
    for (const auto& f : loaded) {
        if (f.motion) motions.push_back({{"name", f.motion->name}, {"frames", f.motion->frames()}, {"fps", f.motion->fps}, {"joints", f.motion->joints()}});
        if (f.markers) motions.push_back({{"name", f.markers->name}, {"frames", f.markers->frames()}, {"fps", f.markers->fps}, {"markers", f.markers->markers()}});
    }
    std::string hex = hash_files(files);
    UploadResult r;
    r.id = "upload:" + hex;
    r.info = {{"id", r.id}, {"kind", "upload"}, {"format", format_name(format)}, {"name", name},
              {"bytes", bytes.size()}, {"motions", motions}, {"content_hash", hex}};
    if (format == FileFormat::Amc) r.info["skeleton"] = skeleton;
    std::lock_guard<std::mutex> lock(mutex_);
    r.created = !store_.has("motions", hex + ".upload");
    if (r.created) {
        std::string record = dump_json(r.info) + "\n" + bytes;
        Quota::Reservation room = quota_ ? quota_->reserve({"motions", hex}, record.size()) : Quota::Reservation();
        store_.write("motions", hex + ".upload", record);
        room.commit(format == FileFormat::Amc ? ArtifactRef{"motions", skeleton.substr(7)} : ArtifactRef{});
    }
    return r;
}

}  // namespace mograph::server
