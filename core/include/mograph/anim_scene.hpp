// What glTF and FBX files hold before it becomes a Motion: a node hierarchy with a rest transform
// per node (translation, rotation, scale) and clips of keyframed channels. The glTF reader
// (gltf.hpp) and the FBX reader (fbx.hpp) each fill one; scene_to_motions() samples every clip
// at a fixed rate into one Motion, so both formats share the same skeleton choice and sampling.
//
// The Motion layout (the page's three.js import must produce the same, see gltf.hpp):
// * Joints: the root is the ground root, the top-most node that moves (FBX armature nodes and
//   other still parents above it are baked into its world transform; Mixamo: mixamorig:Hips).
//   Below it every descendant node that holds no mesh, depth first in file order.
// * Rest offsets are world-space differences of the rest (bind) pose, BVH style: offset(j) =
//   rest world position(j) - rest world position(parent), in metres, Y up. Identity local
//   rotations give back the file's rest pose.
// * Per frame: world position p_j and world rotation R_j of every node (scale removed); the
//   Motion's world rotation of joint j is W_j = R_j * R_j,rest^-1, its local rotation
//   W_parent^-1 * W_j, root_position = p_root. Where a joint's parent-relative position differs
//   from its rest offset (animated translation or scale), Motion::translation holds the difference.
// * Frame f of a clip is the pose at time t0 + f / fps: t0 = the clip's first key, fps = the key
//   rate (1 / the smallest key spacing, rounded to a whole number when within 0.01 of one) unless
//   the options give one; frames = floor((t_last - t0) * fps + 0.01) + 1 (the slack absorbs
//   float32 key times).
#pragma once
#include <string>
#include <vector>

#include "mograph/motion.hpp"

namespace mograph {

struct SceneNode {
    std::string name;
    int parent = -1;                    // parents come before children
    Vec3 translation = Vec3::Zero();    // rest transform, file units
    Quat rotation = Quat::Identity();
    Vec3 scale = Vec3::Ones();
    bool has_mesh = false;              // meshes (and what hangs below them) are not joints
    bool skin_joint = false;            // listed by a skin (glTF) or as a mesh bone (FBX)
};

enum class AnimPath : uint8_t { Translation, Rotation, Scale };
enum class AnimInterp : uint8_t { Linear, Step, CubicSpline };

// One keyframed property of one node. values: 3 (translation, scale) or 4 (rotation x, y, z, w)
// numbers per key; CUBICSPLINE stores in-tangent, value, out-tangent per key (glTF layout).
struct AnimChannel {
    int node = 0;
    AnimPath path = AnimPath::Rotation;
    AnimInterp interp = AnimInterp::Linear;
    std::vector<double> times;          // seconds, increasing
    std::vector<double> values;
    int width() const { return path == AnimPath::Rotation ? 4 : 3; }
};

struct AnimClip {
    std::string name;
    std::vector<AnimChannel> channels;
};

struct AnimScene {
    std::string name;                   // file name, for errors and motion names
    std::string format;                 // "gltf", "fbx"
    std::vector<SceneNode> nodes;
    std::vector<AnimClip> clips;
    double unit_scale = 1.0;            // file units x unit_scale = metres
    std::string unit = "m";
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // file axes -> Y up (a rotation or reflection)
};

struct AnimSampleOptions {
    double fps = 0;                     // 0 = the clip's key rate
};

// Checks a scene from a reader: parents before children, channel node indices, key counts and
// increasing times. Throws ParseError naming the file and the clip/channel.
void validate_scene(const AnimScene& scene);

// Value of one channel at time t (clamped to its first and last key). Rotations are unit quaternions.
Vec3 sample_vec3(const AnimChannel& c, double t);
Quat sample_quat(const AnimChannel& c, double t);

// The joints the motion uses: the ground root first, then its descendants without meshes, each
// after its parent. Throws InputError when nothing is animated and no skin names joints.
std::vector<int> choose_joints(const AnimScene& scene);

// Start time, frame rate and frame count of a clip (see the layout above). The count is a double
// so that callers can check it against limits() before it becomes an int.
double clip_start(const AnimClip& clip);
double clip_fps(const AnimClip& clip, const AnimSampleOptions& opt);
double clip_frames(const AnimClip& clip, double fps);

// One Motion per clip that keys a node, named "<file>#<clip>" ("<file>#<index>" when unnamed).
// Throws InputError when no clip keys a node.
std::vector<Motion> scene_to_motions(const AnimScene& scene, const AnimSampleOptions& opt = {});

}  // namespace mograph
