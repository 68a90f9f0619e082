#pragma once
// Shared helpers of the io tests: a temporary directory removed at scope exit, file writers, a
// literal-only LZF encoder (written from the format description, independent of the decoder) and
// an assertion that an exception has a given type and names the file and the problem.
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace csqmi::io::test {

/// A fresh directory under /tmp, deleted with everything in it when the object dies.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/csqmi_io_test_XXXXXX";
    const char* p = ::mkdtemp(tmpl);
    if (p == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = p;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string file(const std::string& name) const { return path_ + "/" + name; }
  /// Names of the entries in the directory (to prove that a failed write left nothing).
  [[nodiscard]] std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) {
      names.push_back(e.path().filename().string());
    }
    return names;
  }

 private:
  std::string path_;
};

inline void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void appendU32(std::string* s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
inline void appendI32(std::string* s, int32_t v) { appendU32(s, static_cast<uint32_t>(v)); }
inline void appendF32(std::string* s, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  appendU32(s, u);
}
inline void appendF64(std::string* s, double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  appendU32(s, static_cast<uint32_t>(u));
  appendU32(s, static_cast<uint32_t>(u >> 32));
}

/// LZF stream made only of literal runs (control byte n - 1, then n <= 32 bytes).
inline std::string lzfLiterals(const std::string& raw) {
  std::string out;
  for (size_t i = 0; i < raw.size(); i += 32) {
    const size_t n = std::min<size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(raw, i, n);
  }
  return out;
}

/// PCD binary_compressed data section: u32 compressed size, u32 uncompressed size, LZF data.
inline std::string compressedSection(const std::string& soa) {
  const std::string lzf = lzfLiterals(soa);
  std::string s;
  appendU32(&s, static_cast<uint32_t>(lzf.size()));
  appendU32(&s, static_cast<uint32_t>(soa.size()));
  return s + lzf;
}

inline uint32_t floatBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace csqmi::io::test

/// Asserts that `expr` throws `Type` and that the message contains both `file` and `problem`.
#define CSQMI_REQUIRE_THROWS_NAMING(expr, Type, file, problem)                    \
  do {                                                                            \
    REQUIRE_THROWS_AS(expr, Type);                                                \
    REQUIRE_THROWS_WITH(expr, Catch::Contains(file) && Catch::Contains(problem)); \
  } while (false)
