// numpy's .npz, written by hand: a zip archive (stored, no compression) of .npy files (format
// 1.0: magic, header dict padded to 64 bytes, raw little-endian data). numpy.load reads it.
#include <array>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "flexkane/linear.hpp"

namespace flexkane::linear {
namespace {

void put16(std::string& s, std::uint16_t v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>(v >> 8);
}
void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_double(std::string& s, double v) {
  std::uint64_t bits;
  static_assert(sizeof bits == sizeof v);
  std::memcpy(&bits, &v, sizeof v);
  for (int i = 0; i < 8; ++i) s += static_cast<char>((bits >> (8 * i)) & 0xff);
}

std::uint32_t crc32(const std::string& data) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string npy(const NpzArray& a) {
  std::ostringstream h;
  h << "{'descr': '" << a.descr << "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < a.shape.size(); ++i)
    h << a.shape[i] << (a.shape.size() == 1 || i + 1 < a.shape.size() ? "," : "");
  h << "), }";
  std::string header = h.str();
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  put16(out, static_cast<std::uint16_t>(header.size()));
  return out + header + a.data;
}

}  // namespace

NpzArray npz_matrix(const std::string& name, const Eigen::MatrixXd& m) {
  NpzArray a{name, {static_cast<long>(m.rows()), static_cast<long>(m.cols())}, "<f8", {}};
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) put_double(a.data, m(r, c));
  return a;
}

NpzArray npz_complex(const std::string& name, const Eigen::VectorXcd& v) {
  NpzArray a{name, {static_cast<long>(v.size())}, "<c16", {}};
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    put_double(a.data, v[i].real());
    put_double(a.data, v[i].imag());
  }
  return a;
}

NpzArray npz_strings(const std::string& name, const std::vector<std::string>& s) {
  std::size_t width = 1;
  for (const auto& x : s) width = std::max(width, x.size());
  NpzArray a{name, {static_cast<long>(s.size())}, "<U" + std::to_string(width), {}};
  for (const auto& x : s)
    for (std::size_t i = 0; i < width; ++i)  // UTF-32: the names are ASCII
      put32(a.data, i < x.size() ? static_cast<unsigned char>(x[i]) : 0u);
  return a;
}

std::string npz_bytes(const std::vector<NpzArray>& arrays) {
  std::string out, central;
  for (const NpzArray& a : arrays) {
    const std::string name = a.name + ".npy", data = npy(a);
    const std::uint32_t crc = crc32(data), offset = static_cast<std::uint32_t>(out.size());
    auto common = [&](std::string& s) {
      put16(s, 20);    // version needed: 2.0
      put16(s, 0);     // flags
      put16(s, 0);     // stored
      put16(s, 0);     // time
      put16(s, 0x21);  // date: 1980-01-01
      put32(s, crc);
      put32(s, static_cast<std::uint32_t>(data.size()));
      put32(s, static_cast<std::uint32_t>(data.size()));
      put16(s, static_cast<std::uint16_t>(name.size()));
      put16(s, 0);  // extra
    };
    put32(out, 0x04034b50);
    common(out);
    out += name + data;
    put32(central, 0x02014b50);
    put16(central, 20);  // made by
    common(central);
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, 0);  // external attributes
    put32(central, offset);
    central += name;
  }
  const std::uint32_t at = static_cast<std::uint32_t>(out.size());
  out += central;
  put32(out, 0x06054b50);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint16_t>(arrays.size()));
  put16(out, static_cast<std::uint16_t>(arrays.size()));
  put32(out, static_cast<std::uint32_t>(central.size()));
  put32(out, at);
  put16(out, 0);
  return out;
}

}  // namespace flexkane::linear
