// Names that come from outside (command-line arguments, names inside mesh files, sweep
// folders): one rule for all of them, README "Hardening". A name that is not valid UTF-8 is
// refused with exit 2 before anything is written, because every output that carries it
// (summary.json, boxes --json, viewer.html, runs.json) is JSON, whose readers need the exact
// name back; replacing bytes would give a name that matches no file and no mesh.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "planner/scene.h"

namespace uavrhc::app {

/// The offset of the first byte that does not belong to valid UTF-8 (RFC 3629: shortest
/// forms only, no surrogates, at most U+10FFFF), or std::string_view::npos.
std::size_t invalid_utf8_at(std::string_view text);

/// `text` with bytes outside printable ASCII written as \xNN (for messages).
std::string printable(std::string_view text);

/// @throws Error "<where>: '<text>' is not valid UTF-8 (byte 0xNN at offset K)..." when it
/// is not.
void require_utf8(std::string_view text, const std::string& where);

/// Every command-line argument (argv[1..]) must be valid UTF-8. The message names the option
/// before the argument when there is one.
/// @throws Error naming the argument.
void require_utf8_arguments(int argc, const char* const* argv);

/// load_scene() (with the merge patch when given), then the rule above on every name the
/// scene's files brought in: the buildings' names (from mesh files: an OBJ group, a COLLADA
/// node) and the scene's own name.
/// @throws Error as load_scene(), or naming the scene file, the building and its mesh file.
Scene load_named_scene(const std::filesystem::path& file);
Scene load_named_scene(const std::filesystem::path& file, const std::filesystem::path& patch_file);

/// What a sweep folder's absolute path may hold to reach Snakemake intact: valid UTF-8 without
/// control characters; under a cluster (`cluster` true) printable ASCII without ' " \ $ and `,
/// because Snakemake 7.21 writes the path into its job scripts with Python's repr() (which
/// quotes a name holding ' with double quotes, where the shell expands $ and `, and escapes
/// other characters as \xNN, which the shell does not read back).
/// @throws Error "<what>: ...: expected ..." naming the path and the offending character.
void require_workflow_path(const std::filesystem::path& path, const std::string& what,
                           bool cluster);

}  // namespace uavrhc::app
