// SHA-256 (FIPS 180-4) of byte strings and files, for the plan's input checksums.
//
// A small self-contained implementation: roboplace needs checksums of a handful of input files per
// plan and no other cryptography, so it does not depend on OpenSSL.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace roboplace::planner {

/// Incremental SHA-256: Update() any number of times, then Finish() once.
class Sha256 {
 public:
  Sha256();
  void Update(const void* data, size_t size);
  void Update(std::string_view text) { Update(text.data(), text.size()); }
  /// The 32-byte digest; the object must not be updated afterwards.
  std::array<uint8_t, 32> Finish();

 private:
  void Compress(const uint8_t* block);
  std::array<uint32_t, 8> state_;
  std::array<uint8_t, 64> buffer_{};
  size_t buffered_ = 0;
  uint64_t length_ = 0;  ///< Bytes hashed so far.
};

/// Lower-case hex SHA-256 of a byte string.
std::string Sha256Hex(std::string_view data);
/// Lower-case hex SHA-256 of a file's bytes; throws std::runtime_error naming the file.
std::string Sha256FileHex(const std::string& path);

}  // namespace roboplace::planner
