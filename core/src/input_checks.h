// Checks that every reader applies to what it reads, at the boundary: the text is valid UTF-8
// (names travel into JSON, HTML and terminals, which all need it; the readers refuse other bytes
// with the line and column of the first bad one) and numbers stay within kMaxInputMagnitude
// (finite but absurd values such as 1e300 would overflow to inf in squares and sums).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace roboplace {

/// Largest magnitude accepted for a number read from an input file or typed (m, deg, rad or a
/// weight): far beyond any operating room, small enough that products and sums stay finite.
inline constexpr double kMaxInputMagnitude = 1e6;

/// Byte offset of the first byte that does not belong to a valid UTF-8 sequence (overlong forms,
/// surrogates and code points above U+10FFFF included); std::string_view::npos when valid.
std::size_t FindInvalidUtf8(std::string_view text);

/// Throws std::runtime_error "SOURCE: line L, column C: not valid UTF-8 (byte 0xNN)" when
/// `text` is not valid UTF-8; lines and columns count from 1, columns in bytes.
void CheckUtf8(std::string_view text, const std::string& source);

}  // namespace roboplace
