#include "io_detail.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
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

InputFile::InputFile(const std::string& path) : path_(path) {
  // stat() before open(): opening a FIFO for reading would block.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError(path + ": no such file");
  if (S_ISDIR(st.st_mode)) throw IoError(path + ": is a directory, expected a file");
  if (!S_ISREG(st.st_mode)) throw IoError(path + ": not a regular file");
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    const int err = errno;
    ::close(fd_);
    throw IoError(path + ": cannot determine the file size: " + std::strerror(err));
  }
  size_ = static_cast<uint64_t>(st.st_size);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void InputFile::readAt(uint64_t offset, void* dst, size_t n) const {
  auto* out = static_cast<uint8_t*>(dst);
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      throw IoError(path_ + ": read failed after " + std::to_string(done) + " of " +
                    std::to_string(n) + " bytes" +
                    (r < 0 ? std::string(": ") + std::strerror(errno) : std::string()));
    }
    done += static_cast<size_t>(r);
  }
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

Pose poseFromFile(const Eigen::Vector3d& translation, Eigen::Quaterniond q, const char* what) {
  return makePose(translation, q, what);  // makePose copes with huge components
}

}  // namespace csqmi::io::detail
