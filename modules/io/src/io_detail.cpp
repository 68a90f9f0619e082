#include "io_detail.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <filesystem>
#include <fstream>

#include "csqmi/core/error.hpp"

namespace csqmi::io::detail {

namespace fs = std::filesystem;

void requireRegularFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw IoError(path + ": no such file");
  if (fs::is_directory(st)) throw IoError(path + ": is a directory, expected a file");
  if (!fs::is_regular_file(st)) throw IoError(path + ": not a regular file");
}

std::vector<uint8_t> readFilePrefix(const std::string& path, size_t max_bytes, bool* at_eof) {
  requireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));
  std::error_code ec;
  const uintmax_t file_size = fs::file_size(path, ec);
  if (ec) throw IoError(path + ": cannot determine the file size: " + ec.message());
  const size_t n = static_cast<size_t>(std::min<uintmax_t>(file_size, max_bytes));
  std::vector<uint8_t> data(n);
  if (n > 0) {
    in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(n));
    if (static_cast<size_t>(in.gcount()) != n) {
      throw IoError(path + ": read failed after " + std::to_string(in.gcount()) + " of " +
                    std::to_string(n) + " bytes");
    }
  }
  if (at_eof != nullptr) *at_eof = n == file_size;
  return data;
}

std::vector<uint8_t> readWholeFile(const std::string& path) {
  bool at_eof = false;
  return readFilePrefix(path, std::numeric_limits<size_t>::max(), &at_eof);
}

std::string toLower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace csqmi::io::detail
