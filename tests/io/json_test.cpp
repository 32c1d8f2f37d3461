// The JSON pieces every file cadapt writes is made of: numbers round-trip (non-finite as null),
// strings are escaped and made well-formed UTF-8, lists join their elements.

#include "cadapt/io/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

namespace cadapt {
namespace {

TEST(Json, NumbersRoundTripAndNonFiniteIsNull) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 2000; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    const std::string s = json_number(x);
    char* end = nullptr;
    EXPECT_EQ(std::strtod(s.c_str(), &end), x) << s;
    EXPECT_EQ(*end, '\0') << s;
  }
  EXPECT_EQ(json_number(0.5), "0.5");
  EXPECT_EQ(json_number(std::nan("")), "null");
  EXPECT_EQ(json_number(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(json_number(-std::numeric_limits<double>::infinity()), "null");
}

TEST(Json, StringsAreEscapedAndWellFormedUtf8) {
  EXPECT_EQ(json_string("panda_joint1"), "\"panda_joint1\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string(std::string("t\n\x01\x7f", 4)), "\"t\\u000a\\u0001\\u007f\"");
  EXPECT_EQ(json_string("</script>"), "\"</script>\"");  // HTML is not JSON's business
  EXPECT_EQ(json_string("\xce\xb8\xe2\x82\x81"), "\"\xce\xb8\xe2\x82\x81\"");  // θ₁ kept
  EXPECT_EQ(json_string("\xff"), "\"\\ufffd\"");                               // not UTF-8
  EXPECT_EQ(json_string("\xc0\xaf"), "\"\\ufffd\\ufffd\"");                    // overlong
  EXPECT_EQ(json_string("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");         // a surrogate
  EXPECT_EQ(json_string("\xe2\x82"), "\"\\ufffd\\ufffd\"");                    // cut short
  EXPECT_EQ(json_string(std::string("a\0b", 3)), "\"a\\u0000b\"");
}

TEST(Json, ListsJoinTheirElements) {
  EXPECT_EQ(json_array(std::vector<double>{}), "[]");
  EXPECT_EQ(json_array(std::vector<double>{1.0, std::nan(""), -2.5}), "[1, null, -2.5]");
  Vec v(2);
  v << 0.25, 3.0;
  EXPECT_EQ(json_array(v), "[0.25, 3]");
  EXPECT_EQ(json_array(std::vector<std::string>{"a", "b\""}), "[\"a\", \"b\\\"\"]");
}

}  // namespace
}  // namespace cadapt
