// SHA-256 against the FIPS 180-4 / NIST example vectors, and incremental updates in odd chunks.
#include "io/sha256.h"

#include <gtest/gtest.h>

#include <string>

#include "test_support.h"

namespace roboplace::planner {
namespace {

TEST(Sha256, MatchesTheNistVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(
      Sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnop"
                "qklmnopqrlmnopqrsmnopqrstnopqrstu"),
      "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, GivesTheSameDigestForAnyChunking) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text.push_back(static_cast<char>(i * 37 % 251));
  const std::string whole = Sha256Hex(text);
  for (size_t chunk : {1u, 3u, 55u, 56u, 63u, 64u, 65u, 127u}) {
    Sha256 hash;
    for (size_t i = 0; i < text.size(); i += chunk) {
      hash.Update(std::string_view(text).substr(i, chunk));
    }
    const auto digest = hash.Finish();
    std::string hex;
    for (uint8_t byte : digest)
      hex += "0123456789abcdef"[byte >> 4], hex += "0123456789abcdef"[byte & 15];
    EXPECT_EQ(hex, whole) << "chunk " << chunk;
  }
}

TEST(Sha256, HashesFilesByContent) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteFile(dir + "/a.txt", "abc");
  EXPECT_EQ(Sha256FileHex(dir + "/a.txt"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_THROW(Sha256FileHex(dir + "/missing.txt"), std::runtime_error);
}

}  // namespace
}  // namespace roboplace::planner
