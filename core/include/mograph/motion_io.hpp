// One entry point for "here are some files, give me motions": detects each file's format and
// calls the right loader. BVH and C3D files stand alone; an ASF applies to the AMC files that
// follow it (until the next ASF). glTF/GLB and FBX files give one entry per animation clip, named
// "<file>#<clip>" (anim_import.hpp). The CLI, the server and the browser all load through here.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

enum class FileFormat { Bvh, Asf, Amc, C3d, Gltf, Fbx, Unknown };
const char* format_name(FileFormat f);

// From the extension first (case-insensitive), else from the first bytes.
FileFormat detect_format(const std::string& name, std::string_view bytes);

struct NamedBytes {
    std::string name;   // shown in errors; its extension picks the format
    std::string bytes;
};

struct LoadOptions {
    double bvh_unit_scale = 0;  // metres per BVH unit; 0 = detect from the skeleton's height
    bool drop_tpose = false;    // drop a BVH's first frame (the cgspeed T-pose)
    double amc_fps = 120.0;     // AMC stores no rate; CMU captures at 120 Hz
    double asf_unit_scale = 0;  // metres per ASF length unit; 0 = CMU convention
    double anim_fps = 0;        // glTF/FBX sampling rate; 0 = each clip's key rate
};

// A loaded file: a skeletal motion (BVH, ASF+AMC) or markers (C3D). ASF files produce no entry.
struct LoadedFile {
    std::string name;
    FileFormat format = FileFormat::Unknown;
    std::optional<Motion> motion;
    std::optional<MarkerMotion> markers;
};

std::vector<LoadedFile> load_files_from_bytes(const std::vector<NamedBytes>& files, const LoadOptions& = {});
std::vector<LoadedFile> load_files(const std::vector<std::string>& paths, const LoadOptions& = {});

// The same, as skeletal motions for the motion graph (markers become joints: markers_to_motion).
std::vector<Motion> load_motions_from_bytes(const std::vector<NamedBytes>& files, const LoadOptions& = {});
std::vector<Motion> load_motions(const std::vector<std::string>& paths, const LoadOptions& = {});

}  // namespace mograph
