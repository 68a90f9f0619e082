#include "csqmi/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "csqmi/core/error.hpp"

namespace csqmi {

namespace {
constexpr const char* kTmpInfix = ".tmp.";

std::string temporaryName(const std::string& path) {
  std::random_device rd;
  return path + kTmpInfix + std::to_string(::getpid()) + "." + std::to_string(rd() % 1000000);
}

std::string directoryOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// fsync(2) of an open descriptor, retried on EINTR; closes it. Returns 0 or the errno.
int fsyncAndClose(int fd) {
  int rc;
  do {
    rc = ::fsync(fd);
  } while (rc != 0 && errno == EINTR);
  const int err = rc != 0 ? errno : 0;
  ::close(fd);
  return err;
}

// fsync(2) of an already written file: without it, rename can reach the disk before the data
// (ext4 data=writeback, XFS), and a power loss leaves an empty or short file under the final name.
// A read-only descriptor suffices on Linux: fsync flushes the inode, not the descriptor.
void fsyncFile(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw IoError(path + ": the writer did not create its temporary file " + tmp + ": " +
                  std::strerror(errno));
  }
  const int err = fsyncAndClose(fd);
  if (err != 0) throw IoError(path + ": fsync of the written data failed: " + std::strerror(err));
}

// fsync(2) of the directory makes the new directory entry (the rename) durable. File systems that
// cannot sync a directory (EINVAL, e.g. some FUSE mounts) are accepted: the data itself is synced.
void fsyncDirectory(const std::string& path) {
  const std::string dir = directoryOf(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    throw IoError(path + ": renamed into place, but its directory " + dir +
                  " cannot be opened to fsync it: " + std::strerror(errno));
  }
  const int err = fsyncAndClose(fd);
  if (err != 0 && err != EINVAL && err != EROFS) {
    throw IoError(path + ": renamed into place, but fsync of its directory " + dir +
                  " failed: " + std::strerror(err));
  }
}

void renameOver(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot rename temporary file into place: " + err);
  }
}
}  // namespace

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  writeFileAtomicallyVia(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path + ": cannot open for writing: " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw IoError(path + ": write failed (disk full?)");
    out.close();
    if (out.fail()) throw IoError(path + ": closing the file failed");
  });
}

void writeFileAtomicallyVia(const std::string& path,
                            const std::function<void(const std::string& tmp_path)>& write) {
  if (path.empty()) throw IoError("output path is empty");
  const std::string tmp = temporaryName(path);
  try {
    write(tmp);
    fsyncFile(tmp, path);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  renameOver(tmp, path);
  fsyncDirectory(path);
}

bool isAtomicTemporaryName(const std::string& name) {
  // <final>.tmp.<digits>.<digits>, with a non-empty final name.
  const size_t at = name.rfind(kTmpInfix);
  if (at == std::string::npos || at == 0 || name[at - 1] == '/') return false;
  const std::string tail = name.substr(at + std::strlen(kTmpInfix));
  const size_t dot = tail.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == tail.size()) return false;
  for (size_t i = 0; i < tail.size(); ++i) {
    if (i == dot) continue;
    if (!std::isdigit(static_cast<unsigned char>(tail[i]))) return false;
  }
  return true;
}

}  // namespace csqmi
