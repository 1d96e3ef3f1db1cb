#include "input_checks.h"

#include <fmt/format.h>

#include <stdexcept>

namespace roboplace {

std::size_t FindInvalidUtf8(std::string_view text) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  std::size_t k = 0;
  while (k < text.size()) {
    const unsigned char lead = byte(k);
    if (lead < 0x80) {
      ++k;
      continue;
    }
    // Length and the allowed range of the second byte (RFC 3629, table 3-7 of Unicode).
    int length = 0;
    unsigned char low = 0x80, high = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) low = 0xA0;   // No overlong forms.
      if (lead == 0xED) high = 0x9F;  // No surrogates.
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) low = 0x90;
      if (lead == 0xF4) high = 0x8F;  // Nothing above U+10FFFF.
    } else {
      return k;
    }
    if (k + length > text.size()) return k;
    if (byte(k + 1) < low || byte(k + 1) > high) return k;
    for (int i = 2; i < length; ++i) {
      if (byte(k + i) < 0x80 || byte(k + i) > 0xBF) return k;
    }
    k += length;
  }
  return std::string_view::npos;
}

void CheckUtf8(std::string_view text, const std::string& source) {
  const std::size_t bad = FindInvalidUtf8(text);
  if (bad == std::string_view::npos) return;
  std::size_t line = 1, line_start = 0;
  for (std::size_t k = 0; k < bad; ++k) {
    if (text[k] == '\n') {
      ++line;
      line_start = k + 1;
    }
  }
  throw std::runtime_error(fmt::format("{}: line {}, column {}: not valid UTF-8 (byte 0x{:02X})",
                                       source, line, bad - line_start + 1,
                                       static_cast<unsigned char>(text[bad])));
}

}  // namespace roboplace
