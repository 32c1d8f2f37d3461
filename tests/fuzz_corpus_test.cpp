// The configuration fuzzer's seed corpus, run as an ordinary test (the fuzzer itself runs in CI
// for a bounded time with clang; see .ci/run).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../fuzz/config_fuzz_check.hpp"

namespace cadapt {
namespace {

TEST(FuzzCorpus, EverySeedIsHandled) {
  const std::filesystem::path dir = std::filesystem::path(CADAPT_SOURCE_DIR) / "fuzz" / "corpus";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_NO_THROW(EXPECT_TRUE(fuzz::config_input_is_handled(ss.str())) << entry.path())
        << entry.path();
    ++count;
  }
  EXPECT_GE(count, 8) << "seed corpus missing from " << dir;
}

}  // namespace
}  // namespace cadapt
