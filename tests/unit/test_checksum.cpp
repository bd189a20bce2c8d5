// SHA-256 of the kernel cache's checksums against the FIPS 180-4 examples (NIST's "SHA256.pdf"
// test vectors: "abc", the empty string, the 448-bit two-block message, a million 'a's).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "flexkane/checksum.hpp"

TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(flexkane::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(flexkane::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(flexkane::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(flexkane::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, FileDigestEqualsTheDigestOfItsBytes) {
  const auto p = std::filesystem::temp_directory_path() / ("flexkane-test-sha-" + std::to_string(::getpid()));
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes += static_cast<char>(i * 7919 % 251);  // spans several reads
  std::ofstream(p, std::ios::binary) << bytes;
  std::string digest;
  unsigned long long size = 0;
  ASSERT_TRUE(flexkane::file_sha256_hex(p.string(), &digest, &size));
  EXPECT_EQ(size, bytes.size());
  EXPECT_EQ(digest, flexkane::sha256_hex(bytes));
  std::filesystem::remove(p);
  EXPECT_FALSE(flexkane::file_sha256_hex(p.string(), &digest, &size));
}
