// Saving and loading a whole MotionGraph, clips included (so `mograph train graph.json` needs
// nothing else): JSON (nlohmann-json) and a compact little-endian binary, both carrying
// MotionGraph::kFormatVersion. Readers check everything (version, counts, indices, ranges, finite
// numbers, unit quaternions, frame conventions) and throw ParseError naming the field (JSON) or
// the byte offset (binary). Doubles round-trip exactly in both formats. A clip's ground joint
// (Skeleton::ground_joint) is stored only when it is not the root: JSON "ground_joint", binary
// bit 1 of the translation flag followed by an i32. Strings that are not UTF-8 (a C3D label in
// Latin-1) are written to JSON with U+FFFD in place of each bad byte; binary keeps the bytes.
#pragma once
#include <string>
#include <string_view>

#include "mograph/motion_graph.hpp"

namespace mograph {

std::string graph_to_json(const MotionGraph& g);
MotionGraph graph_from_json(std::string_view text, const std::string& name = "<memory>");

// Layout: "MOGRAPHG" magic, u32 version, then params, clips, nodes, edges (see graph_io.cpp).
std::string graph_to_binary(const MotionGraph& g);
MotionGraph graph_from_binary(std::string_view bytes, const std::string& name = "<memory>");

// By content: binary if it starts with the magic, else JSON.
MotionGraph graph_from_bytes(std::string_view bytes, const std::string& name = "<memory>");

// Throws ParseError(name, ...) naming the first inconsistency: node/edge indices, frame ranges,
// the shared-endpoint convention, finite numbers. Both readers call it; builders may too.
void validate_graph(const MotionGraph& g, const std::string& name);

}  // namespace mograph
