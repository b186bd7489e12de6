// Malformed glTF/GLB and FBX (tests/data/malformed/gltf, made by its make_corpus.py): each gives
// a ParseError or InputError naming the file and saying what is wrong, never a crash or a partial
// result; so does every truncation of a good GLB, and random byte damage either loads or errs.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "mograph/anim_import.hpp"
#include "mograph/error.hpp"
#include "mograph/gltf_write.hpp"
#include "mograph/motion_io.hpp"
#include "mograph/rng.hpp"
#include "mograph/synthetic.hpp"
#include "test_support.hpp"

using namespace mograph;
namespace fs = std::filesystem;

namespace {

// What the message must say for each corpus file (the file name is checked for all).
const std::map<std::string, std::string> kSays = {
    {"truncated.glb", "truncated"},
    {"truncated_header.glb", "truncated"},
    {"empty.glb", "empty"},
    {"wrong_json_chunk.glb", "first GLB chunk must be JSON"},
    {"json_chunk_not_json.glb", "does not parse"},
    {"second_chunk_not_bin.glb", "must be BIN"},
    {"version_1.glb", "version 1"},
    {"json_length_past_end.glb", "JSON chunk says"},
    {"missing_bin_chunk.glb", "buffer is missing"},
    {"missing_buffer.glb", "buffer 1, which does not exist"},
    {"missing_accessor.glb", "accessor 7"},
    {"accessor_past_view.glb", "do not fit"},
    {"view_past_buffer.glb", "past the end of buffer"},
    {"rotation_as_vec3.glb", "expected 4"},
    {"bad_interpolation.glb", "SMOOTH"},
    {"missing_sampler.glb", "sampler 5"},
    {"missing_target_node.glb", "node 9"},
    {"node_cycle.glb", "cycle"},
    {"two_parents.glb", "more than one parent"},
    {"no_animation.glb", "no animation"},
    {"bad_matrix.glb", "16 numbers"},
    {"nan_time.glb", "not a number"},
    {"times_not_increasing.glb", "increase"},
    {"external_buffer.gltf", "external files are not read"},
    {"truncated.gltf", "does not parse"},
    {"bad_base64.gltf", "decode"},
    {"no_asset.gltf", "asset"},
    {"fbx_header_only.fbx", "FBX"},
    {"fbx_truncated.fbx", "FBX"},
    {"fbx_not_fbx.fbx", "not an FBX file"},
    {"fbx_no_animation.fbx", "no animation"},
};

std::string load_error(const std::string& path) {
    try {
        load_files({path});
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

bool reader_built(const fs::path& p) { return p.extension() == ".fbx" ? fbx_supported() : gltf_supported(); }

}  // namespace

TEST(GltfMalformed, CorpusFilesSayWhatIsWrongAndNameTheFile) {
    const fs::path dir = test::test_data("malformed/gltf");
    int n = 0;
    for (const auto& [file, phrase] : kSays) {
        fs::path p = dir / file;
        ASSERT_TRUE(fs::exists(p)) << p << " (run make_corpus.py)";
        if (!reader_built(p)) continue;
        std::string msg = load_error(p.string());
        std::printf("%-26s %s\n", file.c_str(), msg.c_str());
        EXPECT_NE(msg.find(p.filename().string()), std::string::npos) << msg;
        EXPECT_NE(msg.find(phrase), std::string::npos) << file << ": " << msg;
        ++n;
    }
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() != ".py";
    EXPECT_EQ(files, int(kSays.size())) << "every corpus file needs an expected message here";
    EXPECT_GE(n, gltf_supported() ? 27 : 0);
}

TEST(GltfMalformed, EveryTruncationOfAGoodGlbIsAParseError) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    WalkerOptions o;
    o.seconds = 0.2;
    std::string glb = write_glb(make_walker(o));
    ASSERT_NO_THROW(import_gltf(glb, "whole.glb"));
    for (size_t n = 0; n < glb.size(); n += (n < 64 ? 1 : 7)) {
        std::string name = "cut" + std::to_string(n) + ".glb";
        try {
            import_gltf(glb.substr(0, n), name);
            ADD_FAILURE() << "a GLB cut to " << n << " of " << glb.size() << " bytes loaded";
        } catch (const ParseError& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    }
}

TEST(GltfMalformed, RandomByteDamageLoadsOrIsAnInputError) {
    if (!gltf_supported()) GTEST_SKIP() << "built without tinygltf";
    WalkerOptions o;
    o.seconds = 0.2;
    const std::string glb = write_glb(make_walker(o));
    Rng rng(15);
    int loaded = 0, rejected = 0;
    for (int trial = 0; trial < 400; ++trial) {
        std::string b = glb;
        for (int k = 0; k < 1 + trial % 4; ++k) b[size_t(rng.below(b.size()))] = char(rng.below(256));
        try {
            auto clips = import_gltf(b, "damaged.glb");
            ++loaded;
            for (const Motion& m : clips) EXPECT_GT(m.frames(), 0);
        } catch (const InputError&) {
            ++rejected;
        }
    }
    std::printf("random damage: %d loaded, %d rejected\n", loaded, rejected);
    EXPECT_EQ(loaded + rejected, 400);
}
