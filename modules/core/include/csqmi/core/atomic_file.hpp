#pragma once
/// @file Crash-safe output: write to a temporary next to the target, then rename over it.
/// A reader never sees a half-written file, and a failed write leaves the old file untouched.
#include <fstream>
#include <functional>
#include <string>

namespace csqmi {

/// Writes `path` atomically: `write` fills a binary stream opened on a temporary file in the same
/// directory; on success the temporary is flushed and renamed to `path`. If `write` throws or the
/// stream fails, the temporary is removed, the exception propagates (IoError for stream failures),
/// and any existing file at `path` is left as it was.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// For writers that need a file name (e.g. third-party libraries): `write` receives the path of a
/// temporary file to create; it is renamed to `path` when `write` returns normally.
void writeFileAtomicallyVia(const std::string& path,
                            const std::function<void(const std::string& tmp_path)>& write);

}  // namespace csqmi
