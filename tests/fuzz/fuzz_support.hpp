#pragma once
// Shared helpers of the fuzz targets. The parsers under test take file names (they check sizes
// against the file's size before allocating), so each input is written to a per-process scratch
// file first; /dev/shm keeps that off the disk when it exists.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace csqmi::fuzz {

/// A scratch file path ending in `extension` (e.g. ".pcd"), unique to this process; removed at
/// exit.
inline std::string scratchPath(const char* extension) {
  const char* dir = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return std::string(dir) + "/csqmi_fuzz_" + std::to_string(::getpid()) + extension;
}

/// Writes the input to `path` (overwriting it). Aborts if that fails: it is the harness's fault.
inline void writeInput(const std::string& path, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

/// Removes the scratch files when the process ends normally.
class ScratchFile {
 public:
  explicit ScratchFile(const char* extension) : path_(scratchPath(extension)) {}
  ~ScratchFile() { std::remove(path_.c_str()); }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }
  const std::string& write(const uint8_t* data, size_t size) {
    writeInput(path_, data, size);
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace csqmi::fuzz
