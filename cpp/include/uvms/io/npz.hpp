#pragma once
/// @file
/// A minimal NPZ writer (what `numpy.load` reads): a zip archive, every member STORED (no
/// compression) and named `NAME.npy`, each an .npy file version 1.0 (magic "\x93NUMPY", version
/// 1 0, uint16 header length, a Python-literal dict {'descr', 'fortran_order', 'shape'} padded
/// with spaces to a multiple of 64 bytes and ending in '\n', then the C-order data). Writes
/// little-endian float64 / int64 arrays and 0-d Unicode strings ('<U', UTF-32). Used after a
/// run, never in the loop (it allocates and does file I/O).

#include <array>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the NPZ writer writes little-endian");

namespace uvms::io {

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) as the zip format wants it.
class Crc32 {
 public:
  Crc32() noexcept {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table_[i] = c;
    }
  }
  [[nodiscard]] std::uint32_t operator()(const void* data, std::size_t n,
                                         std::uint32_t crc = 0) const noexcept {
    const auto* p = static_cast<const unsigned char*>(data);
    crc = ~crc;
    for (std::size_t k = 0; k < n; ++k) crc = table_[(crc ^ p[k]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
  }

 private:
  std::array<std::uint32_t, 256> table_{};
};

/// Builds the archive in memory, then write(path).
class NpzWriter {
 public:
  /// Add `NAME.npy`: `shape` ({} for 0-d), `descr` a NumPy dtype string ("<f8", "<i8"), `data`
  /// the C-order bytes.
  void add(const std::string& name, const std::string& descr,
           const std::vector<std::int64_t>& shape, const void* data, std::size_t bytes) {
    std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (";
    for (std::size_t k = 0; k < shape.size(); ++k)  // as NumPy writes it: (3,) (4, 63) ()
      dict += (k ? ", " : "") + std::to_string(shape[k]);
    if (shape.size() == 1) dict += ',';
    dict += "), }";
    std::size_t total = 10 + dict.size() + 1;  // magic, version, length; the '\n'
    dict.append((64 - total % 64) % 64, ' ');
    dict += '\n';
    std::string npy = std::string("\x93NUMPY\x01\x00", 8);
    put16(npy, static_cast<std::uint16_t>(dict.size()));
    npy += dict;
    npy.append(static_cast<const char*>(data), bytes);
    member(name + ".npy", npy);
  }
  /// A 0-d array of dtype '<U{len}' holding the UTF-8 text `utf8` (numpy.load reads it without
  /// pickle; `str(z[name])` gives it back).
  void add_string(const std::string& name, const std::string& utf8) {
    std::vector<std::uint32_t> u = utf32(utf8);
    if (u.empty()) u.push_back(0);  // '<U0' is not a valid dtype: one NUL, read back as ''
    add(name, "<U" + std::to_string(u.size()), {}, u.data(), 4 * u.size());
  }

  /// Write the archive (throws std::runtime_error naming the path on failure).
  void write(const std::string& path) const {
    std::string central;
    for (const Entry& e : entries_) central += header(e, 0x02014b50u, true);
    std::string end;
    put32(end, 0x06054b50u);
    put16(end, 0);
    put16(end, 0);
    put16(end, static_cast<std::uint16_t>(entries_.size()));
    put16(end, static_cast<std::uint16_t>(entries_.size()));
    put32(end, static_cast<std::uint32_t>(central.size()));
    put32(end, static_cast<std::uint32_t>(body_.size()));
    put16(end, 0);
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error(path + ": cannot write the log");
    out << body_ << central << end;
    out.close();
    if (!out) throw std::runtime_error(path + ": error while writing the log");
  }

 private:
  struct Entry {
    std::string name;
    std::uint32_t crc, size, offset;
  };

  void member(const std::string& name, const std::string& data) {
    if (body_.size() + data.size() > 0xFFFFFFF0u || entries_.size() >= 0xFFFFu)
      throw std::runtime_error(name + ": the log is too large for a zip without zip64 (4 GB)");
    Entry e{name, crc_(data.data(), data.size()), static_cast<std::uint32_t>(data.size()),
            static_cast<std::uint32_t>(body_.size())};
    body_ += header(e, 0x04034b50u, false);
    body_ += data;
    entries_.push_back(e);
  }
  /// A local file header (central = false) or a central directory entry.
  static std::string header(const Entry& e, std::uint32_t sig, bool central) {
    std::string h;
    put32(h, sig);
    if (central) put16(h, 20);  // made by: version 2.0
    put16(h, 20);               // needed to extract: 2.0
    put16(h, 0);                // flags
    put16(h, 0);                // method: stored
    put16(h, 0);                // time 00:00
    put16(h, 0x21);             // date 1980-01-01
    put32(h, e.crc);
    put32(h, e.size);
    put32(h, e.size);
    put16(h, static_cast<std::uint16_t>(e.name.size()));
    put16(h, 0);  // extra field length
    if (central) {
      put16(h, 0);  // comment length
      put16(h, 0);  // disk number
      put16(h, 0);  // internal attributes
      put32(h, 0);  // external attributes
      put32(h, e.offset);
    }
    return h + e.name;
  }
  static void put16(std::string& s, std::uint16_t v) {
    s += static_cast<char>(v & 0xFFu);
    s += static_cast<char>(v >> 8);
  }
  static void put32(std::string& s, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xFFu);
  }
  /// UTF-8 → code points (an invalid byte becomes U+FFFD).
  static std::vector<std::uint32_t> utf32(const std::string& s) {
    std::vector<std::uint32_t> out;
    for (std::size_t k = 0; k < s.size();) {
      const auto c = static_cast<unsigned char>(s[k]);
      const int extra = c < 0x80           ? 0
                        : (c >> 5) == 0x6  ? 1
                        : (c >> 4) == 0xE  ? 2
                        : (c >> 3) == 0x1E ? 3
                                           : -1;
      std::uint32_t cp = extra == 0   ? c
                         : extra == 1 ? (c & 0x1Fu)
                         : extra == 2 ? (c & 0x0Fu)
                                      : (c & 0x07u);
      bool ok = extra >= 0 && k + static_cast<std::size_t>(extra) < s.size();
      for (int j = 1; ok && j <= extra; ++j) {
        const auto d = static_cast<unsigned char>(s[k + static_cast<std::size_t>(j)]);
        ok = (d >> 6) == 0x2;
        cp = (cp << 6) | (d & 0x3Fu);
      }
      out.push_back(ok ? cp : 0xFFFDu);
      k += ok ? static_cast<std::size_t>(extra) + 1 : 1;
    }
    return out;
  }

  Crc32 crc_;
  std::string body_;
  std::vector<Entry> entries_;
};

}  // namespace uvms::io
