#include "mograph/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mograph/detmath.hpp"
#include "mograph/error.hpp"
#include "mograph/kinematics.hpp"
#include "mograph/rng.hpp"

namespace mograph {
namespace {

constexpr double kTwoPi = 2.0 * det::kPi;

Quat rot_x(double a) { return axis_rotation(0, a); }
Quat rot_y(double a) { return axis_rotation(1, a); }
Quat rot_z(double a) { return axis_rotation(2, a); }

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
}
double wrap_pi(double a) { return a - kTwoPi * std::floor((a + det::kPi) / kTwoPi); }

// The Gerono lemniscate x = a sin u, z = a sin u cos u, walked by arc length. A table of the
// cumulative chord length over one period maps arc length s to the curve parameter u.
class Figure8 {
public:
    explicit Figure8(double a) : a_(a) {
        const int M = 8192;
        u_.resize(M + 1);
        len_.resize(M + 1);
        Vec3 prev = point(0.0);
        len_[0] = 0;
        for (int i = 0; i <= M; ++i) {
            u_[i] = kTwoPi * i / M;
            Vec3 p = point(u_[i]);
            if (i > 0) len_[i] = len_[i - 1] + (p - prev).norm();
            prev = p;
        }
    }
    double length() const { return len_.back(); }
    // Ground position and heading (yaw_of convention: atan2(dx, dz)) at arc length s (any real s).
    void at(double s, Vec3& pos, double& heading) const {
        const double L = length();
        s -= L * std::floor(s / L);
        size_t i = size_t(std::upper_bound(len_.begin(), len_.end(), s) - len_.begin());
        i = std::clamp<size_t>(i, 1, len_.size() - 1);
        const double t = (s - len_[i - 1]) / (len_[i] - len_[i - 1]);
        const double u = u_[i - 1] + t * (u_[i] - u_[i - 1]);
        pos = point(u);
        const double c = det::cos(u), c2 = det::cos(2.0 * u);
        heading = det::atan2(a_ * c, a_ * c2);  // tangent (dx/du, dz/du) = (a cos u, a cos 2u)
    }

private:
    Vec3 point(double u) const {
        const double s = det::sin(u), c = det::cos(u);
        return Vec3(a_ * s, 0.0, a_ * s * c);
    }
    double a_;
    std::vector<double> u_, len_;
};

// Gait and body parameters (metres, radians). The seed perturbs a few of them.
struct Gait {
    double stride = 1.3;        // one full cycle (two steps) along the path
    double duty = 0.6;          // fraction of the cycle a foot is on the ground
    double foot_width = 0.09;   // footprint offset from the path, sideways
    double toe_out = 0.08;
    double ankle_height = 0.08; // ankle above the floor with the foot flat
    double heel_off = 0.35;     // foot pitch (heel up) at toe-off
    double dorsiflex = 0.15;    // toes up at mid-swing
    double lift = 0.07;         // extra ankle height at mid-swing
    double hip_height = 0.935;  // mean root height while walking
    double bob = 0.018;         // vertical bob amplitude (two bobs per cycle)
    double sway = 0.02;         // pelvis shift toward the stance foot
    double roll = 0.04;
    double pelvis_yaw = 0.08;
    double tilt = 0.08;
    double arm_swing = 0.35;
    double elbow = 0.25, elbow_swing = 0.2;
    double arm_abduction = 0.12;
};

// Skeleton dimensions (metres).
constexpr double kThigh = 0.45, kShin = 0.44;
const Vec3 kHipOffset(0.09, -0.05, 0.0);  // left hip from the root; right mirrors x
const Vec3 kBall(0.0, -0.06, 0.13);       // ball of the foot from the ankle

struct FootPose {
    Vec3 ankle;
    Quat world;         // foot orientation
    double heading = 0; // yaw of the foot (knee pole direction)
    double toe = 0;     // toe joint pitch relative to the foot
};

class WalkerBuilder {
public:
    WalkerBuilder(const Figure8& path, const Gait& g, double start) : path_(path), g_(g), start_(start) {}

    // Footprint n of foot `side` (+1 left, -1 right): flat ankle position and heading.
    void footprint(int side, long n, Vec3& ankle, double& heading) const {
        const double offset = side > 0 ? 0.0 : 0.5;
        Vec3 p;
        double psi;
        path_.at(start_ + (double(n) + offset) * g_.stride, p, psi);
        const Vec3 left(det::cos(psi), 0.0, -det::sin(psi));
        ankle = p + left * (side * g_.foot_width) + Vec3(0, g_.ankle_height, 0);
        heading = psi + side * g_.toe_out;
    }

    // Stance: the foot sits on footprint n and, late in stance, rolls about the ball (heel-off).
    FootPose stance(int side, long n, double pitch) const {
        FootPose f;
        Vec3 flat;
        footprint(side, n, flat, f.heading);
        const Quat yaw = rot_y(f.heading);
        const Vec3 ball = flat + yaw * kBall;
        f.world = yaw * rot_x(pitch);
        f.ankle = ball - f.world * kBall;
        f.toe = pitch;  // keeps the toes flat on the floor
        return f;
    }

    FootPose foot(int side, double s) const {
        const double offset = side > 0 ? 0.0 : 0.5;
        // Phase in cycles; stance of footprint n spans [n, n + duty) and is centred on the moment
        // the body passes over the footprint.
        const double ph = (s - start_) / g_.stride - offset + 0.5 * g_.duty;
        const long n = long(std::floor(ph));
        const double u = ph - double(n);
        if (u < g_.duty) {
            const double v = u / g_.duty;
            return stance(side, n, g_.heel_off * smoothstep((v - 0.55) / 0.45));
        }
        const double v = (u - g_.duty) / (1.0 - g_.duty);  // swing progress
        const double w = smoothstep(v);
        const FootPose a = stance(side, n, g_.heel_off);
        Vec3 b;
        double hb;
        footprint(side, n + 1, b, hb);
        FootPose f;
        f.heading = a.heading + wrap_pi(hb - a.heading) * w;
        const double pitch = g_.heel_off * (1.0 - smoothstep(2.0 * v)) - g_.dorsiflex * det::sin(det::kPi * v);
        f.world = rot_y(f.heading) * rot_x(pitch);
        f.ankle = a.ankle * (1.0 - w) + b * w + Vec3(0, g_.lift * det::sin(det::kPi * v), 0);
        f.toe = g_.heel_off * (1.0 - smoothstep(2.0 * v));
        return f;
    }

    const Figure8& path_;
    const Gait& g_;
    double start_;
};

// A rotation whose local -Y points along `down` and whose local +Z leans toward `pole`.
Quat bone_frame(const Vec3& down, const Vec3& pole) {
    const Vec3 y = -down.normalized();
    const Vec3 z = (pole - pole.dot(y) * y).normalized();
    const Vec3 x = y.cross(z);
    Eigen::Matrix3d m;
    m.col(0) = x;
    m.col(1) = y;
    m.col(2) = z;
    return Quat(m).normalized();
}

// Two-bone IK: thigh and shin world rotations putting the ankle at `target` (or as close as the
// leg reaches) with the knee bending toward `pole`.
void leg_ik(const Vec3& hip, const Vec3& target, const Vec3& pole, Quat& thigh, Quat& shin) {
    Vec3 to = target - hip;
    double d = to.norm();
    const Vec3 u = to / d;
    d = std::clamp(d, std::fabs(kThigh - kShin) + 0.05, (kThigh + kShin) * 0.9995);
    const double c = (kThigh * kThigh + d * d - kShin * kShin) / (2.0 * kThigh * d);
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const Vec3 p = (pole - pole.dot(u) * u).normalized();
    const Vec3 knee = hip + kThigh * (c * u + s * p);
    const Vec3 ankle = hip + d * u;
    thigh = bone_frame(knee - hip, pole);
    shin = bone_frame(ankle - knee, pole);
}

Skeleton walker_skeleton() {
    using C = Channel;
    const std::vector<Channel> root{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation};
    const std::vector<Channel> rot{C::Zrotation, C::Xrotation, C::Yrotation};
    Skeleton sk;
    auto add = [&](const std::string& name, int parent, Vec3 offset, bool end = false) {
        Joint j;
        j.name = name;
        j.parent = parent;
        j.offset = offset;
        j.end_site = end;
        if (!end) j.channels = parent < 0 ? root : rot;
        sk.joints.push_back(j);
        return sk.size() - 1;
    };
    const int hips = add("Hips", -1, Vec3::Zero());
    const int spine = add("Spine", hips, Vec3(0, 0.10, 0));
    const int chest = add("Chest", spine, Vec3(0, 0.17, 0));
    const int neck = add("Neck", chest, Vec3(0, 0.20, 0));
    const int head = add("Head", neck, Vec3(0, 0.10, 0));
    add("Head_End", head, Vec3(0, 0.15, 0), true);
    for (int side : {+1, -1}) {
        const std::string p = side > 0 ? "Left" : "Right";
        const int sh = add(p + "Shoulder", chest, Vec3(side * 0.04, 0.17, 0));
        const int arm = add(p + "Arm", sh, Vec3(side * 0.14, 0, 0));
        const int fore = add(p + "ForeArm", arm, Vec3(0, -0.28, 0));
        const int hand = add(p + "Hand", fore, Vec3(0, -0.26, 0));
        add(p + "Hand_End", hand, Vec3(0, -0.09, 0), true);
    }
    for (int side : {+1, -1}) {
        const std::string p = side > 0 ? "Left" : "Right";
        const int up = add(p + "UpLeg", hips, Vec3(side * kHipOffset.x(), kHipOffset.y(), 0));
        const int leg = add(p + "Leg", up, Vec3(0, -kThigh, 0));
        const int foot = add(p + "Foot", leg, Vec3(0, -kShin, 0));
        const int toe = add(p + "Toe", foot, kBall);
        add(p + "Toe_End", toe, Vec3(0, 0, 0.06), true);
    }
    return sk;
}

void check_options(const WalkerOptions& o) {
    auto positive = [](double v) { return std::isfinite(v) && v > 0; };
    if (!positive(o.seconds)) throw InputError("walker: seconds must be a positive number");
    if (!positive(o.fps)) throw InputError("walker: fps must be a positive number");
    if (!positive(o.speed) || o.speed > 3.0) throw InputError("walker: speed must be in (0, 3] m/s");
    if (!std::isfinite(o.figure8_width) || o.figure8_width < 2.0)
        throw InputError("walker: figure8_width must be at least 2 m");
}

// The gait of these options: the defaults, jittered by the seed (which also picks where on the
// path the walk starts), strides scaled to the speed.
Gait gait_of(const WalkerOptions& o, const Figure8& path, double& start) {
    Gait g;
    start = 0.0;
    if (o.seed) {
        Rng rng(*o.seed);
        auto jitter = [&](double& v, double rel) { v *= 1.0 + rel * (2.0 * rng.uniform() - 1.0); };
        jitter(g.stride, 0.06);
        jitter(g.arm_swing, 0.25);
        jitter(g.bob, 0.25);
        jitter(g.pelvis_yaw, 0.25);
        jitter(g.roll, 0.25);
        start = rng.uniform() * path.length();
    }
    // Slower walks take shorter strides (stride roughly proportional to speed^0.5 around 1.3 m/s).
    g.stride *= std::sqrt(o.speed / 1.3);
    return g;
}

// The walker's joints by role.
struct Body {
    int spine, chest, neck, head;
    struct Limb { int arm, forearm, hand, upleg, leg, foot, toe; } limb[2];  // [0] left, [1] right

    explicit Body(const Skeleton& sk)
        : spine(sk.find("Spine")), chest(sk.find("Chest")), neck(sk.find("Neck")), head(sk.find("Head")) {
        for (int k = 0; k < 2; ++k) {
            const std::string pre = k == 0 ? "Left" : "Right";
            limb[k] = {sk.find(pre + "Arm"), sk.find(pre + "ForeArm"), sk.find(pre + "Hand"), sk.find(pre + "UpLeg"),
                       sk.find(pre + "Leg"), sk.find(pre + "Foot"), sk.find(pre + "Toe")};
        }
    }
};

// Frame f's pose: pelvis, torso, then each side's arm swing and leg IK. Not inlined, so that
// make_walker's frame loop stays small (see graph_build.cpp's stages).
[[gnu::noinline]] void pose_frame(Motion& m, int f, const Body& b, const Figure8& path, const Gait& g, const WalkerBuilder& walker,
                double start, double speed) {
    const double s = start + speed * (f / m.fps);
    const double cyc = (s - start) / g.stride;  // gait cycles; left mid-stance at integers
    Vec3 p;
    double psi;
    path.at(s, p, psi);
    const Vec3 left(det::cos(psi), 0.0, -det::sin(psi));

    // Pelvis: high at mid-stance (twice a cycle), shifted and rolled toward the stance foot,
    // rotated so the hip of the swinging leg leads (left heel strike at cycle 0.7).
    const double c1 = det::cos(kTwoPi * cyc);
    const double height = g.hip_height + g.bob * det::cos(2.0 * kTwoPi * cyc);
    const double yaw = -g.pelvis_yaw * det::cos(kTwoPi * (cyc - 0.7));
    const double roll = g.roll * c1;
    m.root_position[f] = p + left * (g.sway * c1) + Vec3(0, height, 0);
    const Quat root = rot_y(psi + yaw) * rot_x(g.tilt) * rot_z(roll);
    m.rot(f, 0) = root;

    // Torso counter-rotates (shoulders against the pelvis); the head keeps looking ahead.
    m.rot(f, b.spine) = rot_y(-0.5 * yaw) * rot_x(-0.06) * rot_z(-0.5 * roll);
    m.rot(f, b.chest) = rot_y(-0.9 * yaw) * rot_z(-0.5 * roll);
    m.rot(f, b.neck) = rot_y(0.2 * yaw) * rot_x(0.02);
    m.rot(f, b.head) = rot_y(0.2 * yaw) * rot_x(-0.04);

    for (int side : {+1, -1}) {
        const Body::Limb& L = b.limb[side > 0 ? 0 : 1];
        // Arm forward when the opposite leg is forward (its heel strike: left arm at 0.2).
        const double ph = kTwoPi * (cyc - (side > 0 ? 0.2 : 0.7));
        const double swing = g.arm_swing * det::cos(ph);
        m.rot(f, L.arm) = rot_x(-swing) * rot_z(side * g.arm_abduction);
        m.rot(f, L.forearm) = rot_x(-(g.elbow + g.elbow_swing * (0.5 + 0.5 * det::cos(ph))));
        m.rot(f, L.hand) = rot_x(-0.1);

        // Legs: place the foot, then two-bone IK from the hip.
        const FootPose fp = walker.foot(side, s);
        const Vec3 hip = m.root_position[f] + root * Vec3(side * kHipOffset.x(), kHipOffset.y(), 0);
        const Vec3 pole(det::sin(fp.heading), 0.0, det::cos(fp.heading));
        Quat thigh, shin;
        leg_ik(hip, fp.ankle, pole, thigh, shin);
        m.rot(f, L.upleg) = (root.conjugate() * thigh).normalized();
        m.rot(f, L.leg) = (thigh.conjugate() * shin).normalized();
        m.rot(f, L.foot) = (shin.conjugate() * fp.world).normalized();
        m.rot(f, L.toe) = rot_x(-fp.toe);
    }
}

}  // namespace

Motion make_walker(const WalkerOptions& o) {
    check_options(o);
    const double frames_d = std::round(o.seconds * o.fps) + 1.0;
    if (frames_d > 2e7) throw InputError("walker: seconds * fps is too large (more than 20 million frames)");

    const Figure8 path(0.5 * o.figure8_width);
    double start = 0.0;
    const Gait g = gait_of(o, path, start);

    Motion m;
    m.name = "walker";
    m.format = "synthetic";
    m.unit = "m";
    m.unit_scale = 1.0;
    m.fps = o.fps;
    m.skeleton = walker_skeleton();
    const int J = m.joints();
    const int F = int(frames_d);
    m.root_position.resize(F);
    m.rotation.assign(size_t(F) * J, Quat::Identity());

    const Body body(m.skeleton);
    const WalkerBuilder walker(path, g, start);
    for (int f = 0; f < F; ++f) pose_frame(m, f, body, path, g, walker, start, o.speed);
    return m;
}

std::vector<Motion> make_walker_corpus(int clips, double seconds) {
    if (clips < 1 || clips > 10000) throw InputError("walker corpus: the clip count must be in [1, 10000]");
    std::vector<Motion> out;
    out.reserve(size_t(clips));
    for (int c = 1; c <= clips; ++c) {
        WalkerOptions o;
        o.seconds = seconds;
        o.seed = uint64_t(c);
        o.speed = 1.0 + 0.06 * double((c * 7) % 11);         // 1.0 .. 1.6 m/s
        o.figure8_width = 6.0 + 1.0 * double((c * 5) % 7);  // 6 .. 12 m
        Motion m = make_walker(o);
        m.name = "walker-" + std::to_string(c);
        out.push_back(std::move(m));
    }
    return out;
}

}  // namespace mograph
