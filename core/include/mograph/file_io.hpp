// The only place core touches the filesystem: reading a whole file (with a size limit) so that
// parsers can take bytes, and writing a file atomically.
#pragma once
#include <cstdint>
#include <string>

namespace mograph {

// Whole file as bytes. Throws ParseError(path, "cannot open ...") / "file is larger than ...".
// Without max_bytes the limit is limits().max_file_bytes.
std::string read_file(const std::string& path);
std::string read_file(const std::string& path, uint64_t max_bytes);

// Write via a temporary file in the same folder, fsync, rename: readers see the old file or
// the whole new one, never half of it. Throws InputError on failure.
void write_file_atomic(const std::string& path, const std::string& bytes);

// File name without folders ("a/b/walk.bvh" -> "walk.bvh"), for error messages and names.
std::string base_name(const std::string& path);

}  // namespace mograph
