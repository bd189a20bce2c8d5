// SHA-256 (FIPS 180-4), for the kernel cache's checksums: a damaged or foreign kernel.so is
// found before it is loaded. Small and self-contained (no crypto library is a dependency).
#pragma once

#include <string>
#include <string_view>

namespace flexkane {

// Lower-case hex digest of data.
std::string sha256_hex(std::string_view data);

// Lower-case hex digest of the file's whole content and its size in bytes; false when the file
// cannot be read (then digest and size are left alone).
bool file_sha256_hex(const std::string& path, std::string* digest, unsigned long long* size);

}  // namespace flexkane
