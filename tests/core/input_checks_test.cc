// Input checks (core/input_checks.h): UTF-8 validation: what passes, what is refused, and where the
// message points.
#include "input_checks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace roboplace {
namespace {

TEST(Utf8, AcceptsAsciiAndWellFormedMultibyteText) {
  EXPECT_EQ(FindInvalidUtf8(""), std::string_view::npos);
  EXPECT_EQ(FindInvalidUtf8("robot: guide\n"), std::string_view::npos);
  EXPECT_EQ(FindInvalidUtf8("Kopf \xc3\xa9 \xe2\x82\xac \xf0\x9f\xa4\x96"), std::string_view::npos);
  EXPECT_EQ(FindInvalidUtf8("\xf4\x8f\xbf\xbf"), std::string_view::npos);  // U+10FFFF
}

TEST(Utf8, FindsTheFirstBadByte) {
  EXPECT_EQ(FindInvalidUtf8("ab\xff"), 2u);
  EXPECT_EQ(FindInvalidUtf8("a\xc3"), 1u);             // Truncated sequence.
  EXPECT_EQ(FindInvalidUtf8("a\xc3\x28"), 1u);         // Bad continuation byte.
  EXPECT_EQ(FindInvalidUtf8("\xc0\xaf"), 0u);          // Overlong '/'.
  EXPECT_EQ(FindInvalidUtf8("\xe0\x80\xaf"), 0u);      // Overlong, three bytes.
  EXPECT_EQ(FindInvalidUtf8("x\xed\xa0\x80"), 1u);     // Surrogate U+D800.
  EXPECT_EQ(FindInvalidUtf8("\xf4\x90\x80\x80"), 0u);  // Above U+10FFFF.
  EXPECT_EQ(FindInvalidUtf8("\x80"), 0u);              // Lone continuation byte.
}

TEST(Utf8, CheckNamesTheSourceLineColumnAndByte) {
  EXPECT_NO_THROW(CheckUtf8("fine\n", "scene.yaml"));
  try {
    CheckUtf8("name: a\nrobots:\n  - name: gu\xfe", "scene.yaml");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "scene.yaml: line 3, column 13: not valid UTF-8 (byte 0xFE)");
  }
}

}  // namespace
}  // namespace roboplace
