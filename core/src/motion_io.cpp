#include "mograph/motion_io.hpp"

#include <algorithm>
#include <cctype>

#include "mograph/anim_import.hpp"
#include "mograph/asf_amc.hpp"
#include "mograph/bvh.hpp"
#include "mograph/c3d.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"
#include "mograph/markers.hpp"

namespace mograph {

const char* format_name(FileFormat f) {
    switch (f) {
        case FileFormat::Bvh: return "bvh";
        case FileFormat::Asf: return "asf";
        case FileFormat::Amc: return "amc";
        case FileFormat::C3d: return "c3d";
        case FileFormat::Gltf: return "gltf";
        case FileFormat::Fbx: return "fbx";
        default: return "unknown";
    }
}

namespace {
std::string lower_extension(const std::string& name) {
    auto dot = name.find_last_of('.');
    auto slash = name.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = name.substr(dot + 1);
    for (auto& c : e) c = char(std::tolower((unsigned char)c));
    return e;
}

bool starts_with_word(std::string_view bytes, std::string_view word) {
    size_t i = 0;
    // skip a UTF-8 byte order mark and leading blanks
    if (bytes.substr(0, 3) == "\xEF\xBB\xBF") i = 3;
    while (i < bytes.size() && std::isspace((unsigned char)bytes[i])) ++i;
    return bytes.substr(i, word.size()) == word;
}
}  // namespace

FileFormat detect_format(const std::string& name, std::string_view bytes) {
    std::string e = lower_extension(name);
    if (e == "bvh") return FileFormat::Bvh;
    if (e == "asf") return FileFormat::Asf;
    if (e == "amc") return FileFormat::Amc;
    if (e == "c3d") return FileFormat::C3d;
    if (e == "gltf" || e == "glb") return FileFormat::Gltf;
    if (e == "fbx") return FileFormat::Fbx;
    if (looks_like_gltf(bytes)) return FileFormat::Gltf;
    if (looks_like_fbx(bytes)) return FileFormat::Fbx;
    if (starts_with_word(bytes, "HIERARCHY")) return FileFormat::Bvh;
    if (bytes.size() >= 512 && (unsigned char)bytes[1] == 0x50) return FileFormat::C3d;
    std::string_view head = bytes.substr(0, 4096);
    if (head.find(":bonedata") != std::string_view::npos || head.find(":root") != std::string_view::npos)
        return FileFormat::Asf;
    if (head.find(":FULLY-SPECIFIED") != std::string_view::npos || head.find(":DEGREES") != std::string_view::npos)
        return FileFormat::Amc;
    return FileFormat::Unknown;
}

std::vector<LoadedFile> load_files_from_bytes(const std::vector<NamedBytes>& files, const LoadOptions& opt) {
    std::vector<LoadedFile> out;
    std::optional<AsfSkeleton> asf;
    bool asf_used = true;
    std::string asf_name;
    for (const auto& f : files) {
        LoadedFile lf;
        lf.name = base_name(f.name);
        lf.format = detect_format(f.name, f.bytes);
        switch (lf.format) {
            case FileFormat::Bvh: {
                BvhOptions o;
                o.unit_scale = opt.bvh_unit_scale;
                o.drop_tpose = opt.drop_tpose;
                lf.motion = parse_bvh(f.bytes, lf.name, o);
                break;
            }
            case FileFormat::Asf:
                if (asf && !asf_used) throw InputError(asf_name + ": this ASF skeleton has no AMC file after it");
                asf = parse_asf(f.bytes, lf.name);
                asf_name = lf.name;
                asf_used = false;
                continue;
            case FileFormat::Amc: {
                if (!asf) throw ParseError(lf.name, 0, "an AMC file needs its ASF skeleton listed before it");
                AmcOptions o;
                o.fps = opt.amc_fps;
                o.unit_scale = opt.asf_unit_scale;
                lf.motion = parse_amc(f.bytes, *asf, lf.name, o);
                asf_used = true;
                break;
            }
            case FileFormat::C3d:
                lf.markers = parse_c3d(f.bytes, lf.name);
                break;
            case FileFormat::Gltf:
            case FileFormat::Fbx: {  // one entry per clip
                AnimSampleOptions o;
                o.fps = opt.anim_fps;
                auto clips = lf.format == FileFormat::Gltf ? import_gltf(f.bytes, lf.name, o) : import_fbx(f.bytes, lf.name, o);
                for (auto& m : clips) out.push_back({m.name, lf.format, std::move(m), std::nullopt});
                continue;
            }
            default:
                throw ParseError(lf.name, 0, "unknown file format (expected .bvh, .asf + .amc, .c3d, .gltf/.glb or .fbx)");
        }
        out.push_back(std::move(lf));
    }
    if (asf && !asf_used) throw InputError(asf_name + ": this ASF skeleton has no AMC file after it");
    return out;
}

std::vector<LoadedFile> load_files(const std::vector<std::string>& paths, const LoadOptions& opt) {
    std::vector<NamedBytes> files;
    for (const auto& p : paths) files.push_back({p, read_file(p)});
    return load_files_from_bytes(files, opt);
}

namespace {
std::vector<Motion> as_motions(std::vector<LoadedFile>&& files) {
    std::vector<Motion> out;
    for (auto& f : files) {
        if (f.motion) out.push_back(std::move(*f.motion));
        else if (f.markers) out.push_back(markers_to_motion(*f.markers));
    }
    return out;
}
}  // namespace

std::vector<Motion> load_motions_from_bytes(const std::vector<NamedBytes>& files, const LoadOptions& opt) {
    return as_motions(load_files_from_bytes(files, opt));
}

std::vector<Motion> load_motions(const std::vector<std::string>& paths, const LoadOptions& opt) {
    return as_motions(load_files(paths, opt));
}

}  // namespace mograph
