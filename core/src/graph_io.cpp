#include "mograph/graph_io.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "mograph/error.hpp"
#include "mograph/json_text.hpp"
#include "mograph/limits.hpp"
#include "mograph/params_json.hpp"

namespace mograph {

using nlohmann::json;

namespace {
constexpr char kMagic[8] = {'M', 'O', 'G', 'R', 'A', 'P', 'H', 'G'};
constexpr const char* kJsonFormat = "mograph-graph";

const char* channel_name(Channel c) {
    static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
    return names[int(c)];
}

[[noreturn]] void fail(const std::string& name, const std::string& field, const std::string& reason) {
    throw ParseError(name, 0, field + ": " + reason);
}

// ---------------------------------------------------------------- validation (both formats)
void check_finite(double v, const std::string& name, const std::string& field) {
    if (!std::isfinite(v)) fail(name, field, "not a finite number");
}

void validate_params(const GraphParams& p, const std::string& name) {
    if (!std::isfinite(p.fps) || p.fps <= 0) fail(name, "params.fps", "must be a positive number");
    check_finite(p.window_seconds, name, "params.window_seconds");
    check_finite(p.blend_seconds, name, "params.blend_seconds");
    check_finite(p.ratio, name, "params.ratio");
    check_finite(p.threshold, name, "params.threshold");
}

void validate_skeleton(const Motion& m, const std::string& name, const std::string& f) {
    for (int j = 0; j < m.joints(); ++j) {
        const Joint& jt = m.skeleton.joints[j];
        const std::string jf = f + ".joints[" + std::to_string(j) + "]";
        if (j == 0 && jt.parent != -1) fail(name, jf + ".parent", "the root's parent must be -1");
        if (j > 0 && (jt.parent < 0 || jt.parent >= j))
            fail(name, jf + ".parent", std::to_string(jt.parent) + " is not an earlier joint");
        if (!jt.offset.allFinite()) fail(name, jf + ".offset", "not a finite number");
    }
    if (m.skeleton.ground_joint < 0 || m.skeleton.ground_joint >= m.joints())
        fail(name, f + ".ground_joint", std::to_string(m.skeleton.ground_joint) + " is not a joint index");
}

void validate_poses(const Motion& m, const std::string& name, const std::string& f) {
    if (m.rotation.size() != size_t(m.frames()) * m.joints())
        fail(name, f + ".rotation", "expected frames x joints quaternions");
    if (!m.translation.empty() && m.translation.size() != m.rotation.size())
        fail(name, f + ".translation", "expected none or frames x joints vectors");
    for (int fr = 0; fr < m.frames(); ++fr) {
        if (!m.root_position[fr].allFinite())
            fail(name, f + ".root_position[" + std::to_string(fr) + "]", "not a finite number");
        for (int j = 0; j < m.joints(); ++j) {
            const Quat& q = m.rot(fr, j);
            if (!q.coeffs().allFinite() || std::abs(q.norm() - 1) > 1e-3)
                fail(name, f + ".rotation[frame " + std::to_string(fr) + ", joint " + std::to_string(j) + "]",
                     "not a unit quaternion");
        }
    }
    for (size_t i = 0; i < m.translation.size(); ++i)
        if (!m.translation[i].allFinite()) fail(name, f + ".translation[" + std::to_string(i) + "]", "not a finite number");
}

void validate_clip(const MotionGraph& g, size_t c, const std::string& name) {
    const Motion& m = g.clips[c];
    const std::string f = "clips[" + std::to_string(c) + "]";
    if (m.joints() < 1) fail(name, f + ".joints", "a clip needs at least one joint");
    if (m.joints() != g.clips[0].joints())
        fail(name, f + ".joints", "has " + std::to_string(m.joints()) + " joints, clips[0] has " +
                                      std::to_string(g.clips[0].joints()) + ": all clips share one skeleton");
    if (!std::isfinite(m.fps) || m.fps <= 0) fail(name, f + ".fps", "must be a positive number");
    check_finite(m.unit_scale, name, f + ".unit_scale");
    validate_skeleton(m, name, f);
    validate_poses(m, name, f);
}

void validate_node(const MotionGraph& g, size_t n, const std::string& name) {
    const GraphNode& v = g.nodes[n];
    const std::string f = "nodes[" + std::to_string(n) + "]";
    if (v.clip < 0 || v.clip >= int(g.clips.size()))
        fail(name, f + ".clip", std::to_string(v.clip) + " is not a clip index (there are " +
                                    std::to_string(g.clips.size()) + " clips)");
    if (v.frame < 0 || v.frame >= g.clips[v.clip].frames())
        fail(name, f + ".frame", std::to_string(v.frame) + " is outside clip " + std::to_string(v.clip) + " (" +
                                     std::to_string(g.clips[v.clip].frames()) + " frames)");
}

// Indices, frame ranges and the shared-endpoint convention (motion_graph.hpp).
void validate_edge_frames(const MotionGraph& g, const GraphEdge& e, const std::string& name, const std::string& f) {
    const int N = g.node_count(), C = int(g.clips.size());
    if (e.from < 0 || e.from >= N) fail(name, f + ".from", std::to_string(e.from) + " is not a node index");
    if (e.to < 0 || e.to >= N) fail(name, f + ".to", std::to_string(e.to) + " is not a node index");
    if (e.clip_a < 0 || e.clip_a >= C) fail(name, f + ".clip_a", std::to_string(e.clip_a) + " is not a clip index");
    const int na = g.clips[e.clip_a].frames();
    if (e.a_first < 0 || e.a_last >= na || e.a_first >= e.a_last)
        fail(name, f + ".a_first/a_last", "frames " + std::to_string(e.a_first) + ".." + std::to_string(e.a_last) +
                                              " are not a range of at least two frames inside clip " +
                                              std::to_string(e.clip_a));
    if (e.frames != e.a_last - e.a_first + 1)
        fail(name, f + ".frames", std::to_string(e.frames) + " does not match the frame range");
    const GraphNode &from = g.nodes[e.from], &to = g.nodes[e.to];
    if (from.clip != e.clip_a || from.frame != e.a_first)
        fail(name, f + ".from", "the edge does not start at its from-node's frame");
    if (e.kind == EdgeKind::Original) {
        if (to.clip != e.clip_a || to.frame != e.a_last) fail(name, f + ".to", "the edge does not end at its to-node's frame");
    } else if (e.kind == EdgeKind::Transition) {
        if (e.clip_b < 0 || e.clip_b >= C) fail(name, f + ".clip_b", std::to_string(e.clip_b) + " is not a clip index");
        if (e.b_first < 0 || e.b_last >= g.clips[e.clip_b].frames() || e.b_last - e.b_first != e.a_last - e.a_first)
            fail(name, f + ".b_first/b_last", "not a range of the blend's length inside clip " + std::to_string(e.clip_b));
        if (to.clip != e.clip_b || to.frame != e.b_last)
            fail(name, f + ".to", "the transition does not end at its to-node's frame");
    } else {
        fail(name, f + ".kind", "unknown edge kind");
    }
}

void validate_edge(const MotionGraph& g, size_t i, const std::string& name) {
    const GraphEdge& e = g.edges[i];
    const std::string f = "edges[" + std::to_string(i) + "]";
    validate_edge_frames(g, e, name, f);
    check_finite(e.duration, name, f + ".duration");
    if (e.duration < 0) fail(name, f + ".duration", "must not be negative");
    check_finite(e.dx, name, f + ".dx");
    check_finite(e.dz, name, f + ".dz");
    check_finite(e.dyaw, name, f + ".dyaw");
    check_finite(e.distance, name, f + ".distance");
    check_finite(e.align.theta, name, f + ".align");
    check_finite(e.align.x0, name, f + ".align");
    check_finite(e.align.z0, name, f + ".align");
}
}  // namespace

void validate_graph(const MotionGraph& g, const std::string& name) {
    validate_params(g.params, name);
    for (size_t c = 0; c < g.clips.size(); ++c) validate_clip(g, c, name);
    for (size_t n = 0; n < g.nodes.size(); ++n) validate_node(g, n, name);
    for (size_t i = 0; i < g.edges.size(); ++i) validate_edge(g, i, name);
}

// ---------------------------------------------------------------- JSON
namespace {
// Field access that names the field on failure.
struct Reader {
    const std::string& name;
    const json& at(const json& obj, const char* key, const std::string& path) const {
        if (!obj.is_object()) fail(name, path, "expected an object");
        auto it = obj.find(key);
        if (it == obj.end()) fail(name, path + "." + key, "missing");
        return *it;
    }
    double number(const json& v, const std::string& path) const {
        if (!v.is_number()) fail(name, path, "expected a number");
        double d = v.get<double>();
        if (!std::isfinite(d)) fail(name, path, "not a finite number");
        return d;
    }
    int integer(const json& v, const std::string& path) const {
        if (!v.is_number_integer()) fail(name, path, "expected an integer");
        if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(std::numeric_limits<int>::max()))
            fail(name, path, "integer out of range");
        auto i = v.get<int64_t>();
        if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max())
            fail(name, path, "integer out of range");
        return int(i);
    }
    std::string string(const json& v, const std::string& path) const {
        if (!v.is_string()) fail(name, path, "expected a string");
        return v.get<std::string>();
    }
    const json& array(const json& v, const std::string& path, size_t expect = SIZE_MAX) const {
        if (!v.is_array()) fail(name, path, "expected an array");
        if (expect != SIZE_MAX && v.size() != expect)
            fail(name, path, "expected " + std::to_string(expect) + " values, found " + std::to_string(v.size()));
        return v;
    }
    double num(const json& obj, const char* key, const std::string& path) const { return number(at(obj, key, path), path + "." + key); }
    int integer(const json& obj, const char* key, const std::string& path) const { return integer(at(obj, key, path), path + "." + key); }
};

// Writing: graph params and edges in params_json.hpp's dialect, plus what only files hold.
json file_edge_json(const GraphEdge& e) {
    json j = edge_json(e);
    j["align"] = {e.align.theta, e.align.x0, e.align.z0};
    return j;
}

json clip_file_json(const Motion& m) {
    json c;
    c["name"] = m.name;
    c["format"] = m.format;
    c["fps"] = m.fps;
    c["unit"] = m.unit;
    c["unit_scale"] = m.unit_scale;
    json joints = json::array();
    for (const Joint& jt : m.skeleton.joints) {
        json ch = json::array();
        for (Channel x : jt.channels) ch.push_back(channel_name(x));
        joints.push_back({{"name", jt.name}, {"parent", jt.parent}, {"offset", {jt.offset.x(), jt.offset.y(), jt.offset.z()}},
                          {"channels", ch}, {"end_site", jt.end_site}});
    }
    c["joints"] = joints;
    if (m.skeleton.ground_joint != 0) c["ground_joint"] = m.skeleton.ground_joint;  // only when not the root
    c["frames"] = m.frames();
    std::vector<double> root, rot, tr;
    root.reserve(3 * m.root_position.size());
    for (auto& v : m.root_position) root.insert(root.end(), {v.x(), v.y(), v.z()});
    rot.reserve(4 * m.rotation.size());
    for (auto& q : m.rotation) rot.insert(rot.end(), {q.w(), q.x(), q.y(), q.z()});
    for (auto& v : m.translation) tr.insert(tr.end(), {v.x(), v.y(), v.z()});
    c["root_position"] = root;
    c["rotation"] = rot;  // w, x, y, z per joint per frame
    c["translation"] = tr;
    return c;
}

// Reading: every field required, each error naming it.
json parse_json_root(std::string_view text, const std::string& name) {
    json root;
    try {
        root = json::parse(text.begin(), text.end());
    } catch (const json::parse_error& e) {
        throw ParseError(name, 0, long(e.byte), std::string("not valid JSON: ") + e.what());
    } catch (const json::exception& e) {  // e.g. out_of_range 406: a number too large (found by fuzzing)
        throw ParseError(name, 0, std::string("not valid JSON: ") + e.what());
    }
    Reader r{name};
    if (!root.is_object()) fail(name, "(top level)", "expected a JSON object");
    if (r.string(r.at(root, "format", "(top level)"), "format") != kJsonFormat)
        fail(name, "format", std::string("not a motion graph (expected \"") + kJsonFormat + "\")");
    int version = r.integer(root, "version", "(top level)");
    if (version != MotionGraph::kFormatVersion)
        fail(name, "version", "unsupported format version " + std::to_string(version) + " (this build reads " +
                                  std::to_string(MotionGraph::kFormatVersion) + ")");
    return root;
}

GraphParams read_params(const Reader& r, const json& root) {
    const json& p = r.at(root, "params", "(top level)");
    GraphParams out;
    out.fps = r.num(p, "fps", "params");
    out.window_seconds = r.num(p, "window_seconds", "params");
    out.blend_seconds = r.num(p, "blend_seconds", "params");
    out.ratio = r.num(p, "ratio", "params");
    out.threshold = r.num(p, "threshold", "params");
    out.min_clip_gap_frames = r.integer(p, "min_clip_gap_frames", "params");
    return out;
}

Joint read_joint(const Reader& r, const json& jj, const std::string& jf) {
    Joint jt;
    jt.name = r.string(r.at(jj, "name", jf), jf + ".name");
    jt.parent = r.integer(jj, "parent", jf);
    const json& off = r.array(r.at(jj, "offset", jf), jf + ".offset", 3);
    for (int k = 0; k < 3; ++k) jt.offset[k] = r.number(off[k], jf + ".offset");
    const json& ch = r.array(r.at(jj, "channels", jf), jf + ".channels");
    for (auto& x : ch) {
        std::string s = r.string(x, jf + ".channels");
        int found = -1;
        for (int k = 0; k < 6; ++k) if (s == channel_name(Channel(k))) found = k;
        if (found < 0) fail(r.name, jf + ".channels", "unknown channel '" + s + "'");
        jt.channels.push_back(Channel(found));
    }
    const json& es = r.at(jj, "end_site", jf);
    if (!es.is_boolean()) fail(r.name, jf + ".end_site", "expected true or false");
    jt.end_site = es.get<bool>();
    return jt;
}

void read_poses(const Reader& r, const json& cj, const std::string& f, Motion& m) {
    const int frames = r.integer(cj, "frames", f);
    if (frames < 0) fail(r.name, f + ".frames", "must not be negative");
    const size_t F = size_t(frames), J = size_t(m.joints());
    const json& root_pos = r.array(r.at(cj, "root_position", f), f + ".root_position", 3 * F);
    const json& rot = r.array(r.at(cj, "rotation", f), f + ".rotation", 4 * F * J);
    const json& tr = r.array(r.at(cj, "translation", f), f + ".translation");
    if (!tr.empty() && tr.size() != 3 * F * J)
        fail(r.name, f + ".translation", "expected none or " + std::to_string(3 * F * J) + " values, found " +
                                             std::to_string(tr.size()));
    m.root_position.resize(F);
    for (size_t i = 0; i < F; ++i)
        for (int k = 0; k < 3; ++k) m.root_position[i][k] = r.number(root_pos[3 * i + k], f + ".root_position");
    m.rotation.resize(F * J);
    for (size_t i = 0; i < F * J; ++i)
        m.rotation[i] = Quat(r.number(rot[4 * i], f + ".rotation"), r.number(rot[4 * i + 1], f + ".rotation"),
                             r.number(rot[4 * i + 2], f + ".rotation"), r.number(rot[4 * i + 3], f + ".rotation"));
    m.translation.resize(tr.size() / 3);
    for (size_t i = 0; i < m.translation.size(); ++i)
        for (int k = 0; k < 3; ++k) m.translation[i][k] = r.number(tr[3 * i + k], f + ".translation");
}

Motion read_clip(const Reader& r, const json& cj, const std::string& f) {
    Motion m;
    m.name = r.string(r.at(cj, "name", f), f + ".name");
    m.format = r.string(r.at(cj, "format", f), f + ".format");
    m.fps = r.num(cj, "fps", f);
    m.unit = r.string(r.at(cj, "unit", f), f + ".unit");
    m.unit_scale = r.num(cj, "unit_scale", f);
    const json& joints = r.array(r.at(cj, "joints", f), f + ".joints");
    for (size_t j = 0; j < joints.size(); ++j) m.skeleton.joints.push_back(read_joint(r, joints[j], f + ".joints[" + std::to_string(j) + "]"));
    if (cj.contains("ground_joint")) m.skeleton.ground_joint = r.integer(cj, "ground_joint", f);  // absent: the root
    read_poses(r, cj, f, m);
    return m;
}

// A top-level list, refused when longer than `limit` (limits.hpp names it `what`).
const json& read_list(const Reader& r, const json& root, const char* key, int64_t limit, const char* what) {
    const json& list = r.array(r.at(root, key, "(top level)"), key);
    if (int64_t(list.size()) > limit)
        fail(r.name, key, std::to_string(list.size()) + " " + key + " is more than the limit of " + std::to_string(limit) +
                              " (limits()." + what + ")");
    return list;
}

GraphEdge read_edge(const Reader& r, const json& ej, const std::string& f) {
    GraphEdge e;
    e.from = r.integer(ej, "from", f);
    e.to = r.integer(ej, "to", f);
    std::string kind = r.string(r.at(ej, "kind", f), f + ".kind");
    if (kind == "original") e.kind = EdgeKind::Original;
    else if (kind == "transition") e.kind = EdgeKind::Transition;
    else fail(r.name, f + ".kind", "expected \"original\" or \"transition\", found \"" + kind + "\"");
    e.clip_a = r.integer(ej, "clip_a", f);
    e.a_first = r.integer(ej, "a_first", f);
    e.a_last = r.integer(ej, "a_last", f);
    e.clip_b = r.integer(ej, "clip_b", f);
    e.b_first = r.integer(ej, "b_first", f);
    e.b_last = r.integer(ej, "b_last", f);
    e.frames = r.integer(ej, "frames", f);
    e.duration = r.num(ej, "duration", f);
    e.dx = r.num(ej, "dx", f);
    e.dz = r.num(ej, "dz", f);
    e.dyaw = r.num(ej, "dyaw", f);
    e.distance = r.num(ej, "distance", f);
    const json& al = r.array(r.at(ej, "align", f), f + ".align", 3);
    e.align.theta = r.number(al[0], f + ".align");
    e.align.x0 = r.number(al[1], f + ".align");
    e.align.z0 = r.number(al[2], f + ".align");
    return e;
}
}  // namespace

std::string graph_to_json(const MotionGraph& g) {
    json root;
    root["format"] = kJsonFormat;
    root["version"] = MotionGraph::kFormatVersion;
    root["params"] = graph_params_json(g.params);
    json clips = json::array(), nodes = json::array(), edges = json::array();
    for (const Motion& m : g.clips) clips.push_back(clip_file_json(m));
    for (auto& v : g.nodes) nodes.push_back({v.clip, v.frame});
    for (auto& e : g.edges) edges.push_back(file_edge_json(e));
    root["clips"] = std::move(clips);
    root["nodes"] = std::move(nodes);
    root["edges"] = std::move(edges);
    return dump_json(root);
}

MotionGraph graph_from_json(std::string_view text, const std::string& name) {
    const json root = parse_json_root(text, name);
    const Reader r{name};
    MotionGraph g;
    g.params = read_params(r, root);
    const json& clips = r.array(r.at(root, "clips", "(top level)"), "clips");
    for (size_t c = 0; c < clips.size(); ++c) g.clips.push_back(read_clip(r, clips[c], "clips[" + std::to_string(c) + "]"));
    const json& nodes = read_list(r, root, "nodes", limits().max_graph_nodes, "max_graph_nodes");
    for (size_t n = 0; n < nodes.size(); ++n) {
        const std::string f = "nodes[" + std::to_string(n) + "]";
        const json& v = r.array(nodes[n], f, 2);
        g.nodes.push_back({r.integer(v[0], f + ".clip"), r.integer(v[1], f + ".frame")});
    }
    const json& edges = read_list(r, root, "edges", limits().max_graph_edges, "max_graph_edges");
    for (size_t i = 0; i < edges.size(); ++i) g.edges.push_back(read_edge(r, edges[i], "edges[" + std::to_string(i) + "]"));
    validate_graph(g, name);
    g.rebuild_adjacency();
    return g;
}

// ---------------------------------------------------------------- binary
namespace {
struct Writer {
    std::string out;
    template <class T> void put(T v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
    void str(const std::string& s) { put(uint32_t(s.size())); out += s; }
    void vec(const Vec3& v) { put(v.x()); put(v.y()); put(v.z()); }
};

struct Cursor {
    std::string_view bytes;
    const std::string& name;
    size_t pos = 0;
    [[noreturn]] void error(const std::string& reason) const { throw ParseError(name, 0, long(pos), reason); }
    void need(size_t n, const char* what) const {
        if (bytes.size() - pos < n)
            error(std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
                  std::to_string(bytes.size() - pos) + " left");
    }
    template <class T> T get(const char* what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, bytes.data() + pos, sizeof v);
        pos += sizeof v;
        return v;
    }
    double real(const char* what) {
        size_t at = pos;
        double v = get<double>(what);
        if (!std::isfinite(v)) { pos = at; error(std::string(what) + " is not a finite number"); }
        return v;
    }
    Vec3 vec(const char* what) { double x = real(what), y = real(what), z = real(what); return Vec3(x, y, z); }
    std::string str(const char* what) {
        uint32_t n = get<uint32_t>(what);
        if (n > limits().max_string_bytes) {
            pos -= 4;
            error(std::string(what) + ": string length " + std::to_string(n) + " is more than the limit of " +
                  std::to_string(limits().max_string_bytes) + " bytes (limits().max_string_bytes)");
        }
        need(n, what);
        std::string s(bytes.substr(pos, n));
        pos += n;
        return s;
    }
    // A count of items each at least `min_bytes` long: must fit in what is left.
    size_t count(const char* what, size_t min_bytes) {
        uint64_t n = get<uint32_t>(what);
        if (n * min_bytes > bytes.size() - pos) {
            pos -= 4;
            error(std::string(what) + " = " + std::to_string(n) + " cannot fit in the " +
                  std::to_string(bytes.size() - pos - 4) + " bytes left");
        }
        return size_t(n);
    }
};

void write_clip(Writer& w, const Motion& m) {
    w.str(m.name); w.str(m.format); w.put(m.fps); w.str(m.unit); w.put(m.unit_scale);
    w.put(uint32_t(m.joints()));
    for (const Joint& jt : m.skeleton.joints) {
        w.str(jt.name);
        w.put(int32_t(jt.parent));
        w.vec(jt.offset);
        w.put(uint8_t(jt.channels.size()));
        for (Channel c : jt.channels) w.put(uint8_t(c));
        w.put(uint8_t(jt.end_site));
    }
    w.put(uint32_t(m.frames()));
    for (auto& v : m.root_position) w.vec(v);
    for (auto& q : m.rotation) { w.put(q.w()); w.put(q.x()); w.put(q.y()); w.put(q.z()); }
    // Bit 0: a translation table follows; bit 1: the ground joint (i32) comes first (only written
    // when it is not the root, so such files are byte for byte what they were before it existed).
    const bool ground = m.skeleton.ground_joint != 0;
    w.put(uint8_t((m.translation.empty() ? 0 : 1) | (ground ? 2 : 0)));
    if (ground) w.put(int32_t(m.skeleton.ground_joint));
    for (auto& v : m.translation) w.vec(v);
}

void read_header(Cursor& in) {
    in.need(8, "the magic");
    if (in.bytes.substr(0, 8) != std::string_view(kMagic, 8)) in.error("not a mograph binary graph (bad magic)");
    in.pos = 8;
    uint32_t version = in.get<uint32_t>("version");
    if (version != uint32_t(MotionGraph::kFormatVersion)) {
        in.pos -= 4;
        in.error("unsupported format version " + std::to_string(version) + " (this build reads " +
                 std::to_string(MotionGraph::kFormatVersion) + ")");
    }
}

GraphParams read_params(Cursor& in) {
    GraphParams p;
    p.fps = in.real("params.fps");
    p.window_seconds = in.real("params.window_seconds");
    p.blend_seconds = in.real("params.blend_seconds");
    p.ratio = in.real("params.ratio");
    p.threshold = in.real("params.threshold");
    p.min_clip_gap_frames = in.get<int32_t>("params.min_clip_gap_frames");
    return p;
}

Joint read_joint(Cursor& in) {
    Joint jt;
    jt.name = in.str("joint name");
    jt.parent = in.get<int32_t>("joint parent");
    jt.offset = in.vec("joint offset");
    uint8_t nc = in.get<uint8_t>("channel count");
    for (int k = 0; k < nc; ++k) {
        uint8_t ch = in.get<uint8_t>("channel");
        if (ch > 5) { in.pos -= 1; in.error("unknown channel code " + std::to_string(ch)); }
        jt.channels.push_back(Channel(ch));
    }
    uint8_t es = in.get<uint8_t>("end_site");
    if (es > 1) { in.pos -= 1; in.error("end_site must be 0 or 1"); }
    jt.end_site = es;
    return jt;
}

Motion read_clip(Cursor& in) {
    Motion m;
    m.name = in.str("clip name");
    m.format = in.str("clip format");
    m.fps = in.real("clip fps");
    m.unit = in.str("clip unit");
    m.unit_scale = in.real("clip unit_scale");
    const size_t J = in.count("joint count", 34);
    for (size_t j = 0; j < J; ++j) m.skeleton.joints.push_back(read_joint(in));
    const size_t F = in.count("frame count", 24 + 32 * J);
    m.root_position.resize(F);
    for (auto& v : m.root_position) v = in.vec("root position");
    m.rotation.resize(F * J);
    for (auto& q : m.rotation) {
        double w = in.real("rotation"), x = in.real("rotation"), y = in.real("rotation"), z = in.real("rotation");
        q = Quat(w, x, y, z);
    }
    const uint8_t flags = in.get<uint8_t>("translation flag");
    if (flags > 3) { in.pos -= 1; in.error("translation flag must be 0 to 3"); }
    if (flags & 2) m.skeleton.ground_joint = in.get<int32_t>("ground joint");
    if (flags & 1) {
        in.need(F * J * 24, "translations");
        m.translation.resize(F * J);
        for (auto& v : m.translation) v = in.vec("translation");
    }
    return m;
}

// A count of items of at least `min_bytes` each, refused above `limit` (limits.hpp names it `what`).
size_t read_limited_count(Cursor& in, const char* label, size_t min_bytes, int64_t limit, const char* what) {
    const size_t n = in.count((std::string(label) + " count").c_str(), min_bytes);
    if (int64_t(n) > limit) {
        in.pos -= 4;
        in.error(std::string(label) + " count " + std::to_string(n) + " is more than the limit of " + std::to_string(limit) +
                 " (limits()." + what + ")");
    }
    return n;
}

GraphEdge read_edge(Cursor& in) {
    GraphEdge e;
    e.from = in.get<int32_t>("edge from");
    e.to = in.get<int32_t>("edge to");
    uint8_t kind = in.get<uint8_t>("edge kind");
    if (kind > 1) { in.pos -= 1; in.error("unknown edge kind " + std::to_string(kind)); }
    e.kind = EdgeKind(kind);
    for (int* v : {&e.clip_a, &e.a_first, &e.a_last, &e.clip_b, &e.b_first, &e.b_last, &e.frames}) *v = in.get<int32_t>("edge field");
    for (double* v : {&e.duration, &e.dx, &e.dz, &e.dyaw, &e.distance, &e.align.theta, &e.align.x0, &e.align.z0})
        *v = in.real("edge field");
    return e;
}
}  // namespace

std::string graph_to_binary(const MotionGraph& g) {
    Writer w;
    w.out.append(kMagic, 8);
    w.put(uint32_t(MotionGraph::kFormatVersion));
    const GraphParams& p = g.params;
    w.put(p.fps); w.put(p.window_seconds); w.put(p.blend_seconds); w.put(p.ratio); w.put(p.threshold);
    w.put(int32_t(p.min_clip_gap_frames));
    w.put(uint32_t(g.clips.size()));
    for (const Motion& m : g.clips) write_clip(w, m);
    w.out.reserve(w.out.size() + 8 + 8 * g.nodes.size() + (4 * 9 + 1 + 8 * 8) * g.edges.size());  // exact
    w.put(uint32_t(g.nodes.size()));
    for (auto& v : g.nodes) { w.put(int32_t(v.clip)); w.put(int32_t(v.frame)); }
    w.put(uint32_t(g.edges.size()));
    for (auto& e : g.edges) {
        w.put(int32_t(e.from)); w.put(int32_t(e.to)); w.put(uint8_t(e.kind));
        for (int v : {e.clip_a, e.a_first, e.a_last, e.clip_b, e.b_first, e.b_last, e.frames}) w.put(int32_t(v));
        for (double v : {e.duration, e.dx, e.dz, e.dyaw, e.distance, e.align.theta, e.align.x0, e.align.z0}) w.put(v);
    }
    return std::move(w.out);
}

MotionGraph graph_from_binary(std::string_view bytes, const std::string& name) {
    Cursor in{bytes, name};
    read_header(in);
    MotionGraph g;
    g.params = read_params(in);
    const size_t clips = in.count("clip count", 37);
    for (size_t c = 0; c < clips; ++c) g.clips.push_back(read_clip(in));
    const size_t N = read_limited_count(in, "node", 8, limits().max_graph_nodes, "max_graph_nodes");
    for (size_t n = 0; n < N; ++n) {
        int clip = in.get<int32_t>("node clip");
        int frame = in.get<int32_t>("node frame");
        g.nodes.push_back({clip, frame});
    }
    const size_t E = read_limited_count(in, "edge", 4 * 9 + 1 + 8 * 8, limits().max_graph_edges, "max_graph_edges");
    for (size_t i = 0; i < E; ++i) g.edges.push_back(read_edge(in));
    if (in.pos != bytes.size()) in.error(std::to_string(bytes.size() - in.pos) + " unexpected bytes after the graph");
    validate_graph(g, name);
    g.rebuild_adjacency();
    return g;
}

MotionGraph graph_from_bytes(std::string_view bytes, const std::string& name) {
    if (bytes.size() >= 8 && bytes.substr(0, 8) == std::string_view(kMagic, 8)) return graph_from_binary(bytes, name);
    return graph_from_json(bytes, name);
}

}  // namespace mograph
