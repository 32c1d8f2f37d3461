#pragma once
// The property the configuration fuzzer checks, shared with the seed-corpus test: any input
// either parses into a valid configuration that round-trips through to_yaml unchanged, or is
// rejected with a ConfigError. Returns false when the round trip changes the configuration; any
// other exception escapes (and is a bug).

#include <string>

#include "cadapt/config.hpp"

namespace cadapt::fuzz {

inline bool config_input_is_handled(const std::string& text) {
  try {
    const Config c = parse_config(text, {}, "<fuzz>");
    const std::string yaml = to_yaml(c);
    return to_yaml(parse_config(yaml, {}, "<roundtrip>")) == yaml;
  } catch (const ConfigError&) {
    return true;  // rejected with a message: the expected outcome for bad input
  }
}

}  // namespace cadapt::fuzz
