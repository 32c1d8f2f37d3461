#pragma once
// The bounds of config.hpp's `limits` as checks: the size of a configuration's text and YAML tree
// before it is read, and the quantities its settings imply (steps, buffers) before a run starts.

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "cadapt/config/config.hpp"

namespace cadapt::detail {

/// Reads the configuration file at `path`: a regular file (checked on the open descriptor, so a
/// FIFO or device is refused without blocking on it) of at most limits::kConfigBytes.
std::string read_config_file(const std::string& path);

/// Throws ConfigError (naming `origin`) if `text` is longer than limits::kConfigBytes.
void check_text_size(const std::string& text, const std::string& origin);

/// Throws ConfigError (naming `origin`) if the tree, with every alias expanded, has more than
/// limits::kConfigNodes nodes or is nested deeper than limits::kConfigDepth. Stops counting at
/// the bound, so an alias bomb costs no more than a legitimate tree of that size. Returns the
/// number of nodes.
std::size_t check_tree_size(const YAML::Node& root, const std::string& origin);

/// Throws ConfigError naming `key` (and `from`, the file position or "--set") if a list of
/// `count` items is longer than `bound` (what `what` counts).
void check_list_length(std::size_t count, std::size_t bound, const std::string& key,
                       const std::string& from, const char* what);

/// `scenario.name` is one file-name component (it names the default output folder); the number
/// of control periods, substeps and the buffers a setting implies are within `limits`. Throws
/// ConfigError naming the key.
void validate_bounds(const Config& config, long joints, long parameters);

}  // namespace cadapt::detail
