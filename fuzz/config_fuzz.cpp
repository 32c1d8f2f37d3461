// libFuzzer target over configuration parsing and validation (property: config_fuzz_check.hpp).
// Anything but a ConfigError or a clean round trip — another exception, a crash, a sanitizer
// report — is a bug. Run: config_fuzz -max_total_time=60 fuzz/corpus

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "config_fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (!cadapt::fuzz::config_input_is_handled(text)) std::abort();
  return 0;
}
