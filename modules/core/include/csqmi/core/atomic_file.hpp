#pragma once
/// @file Crash-safe output: write to a temporary next to the target, fsync it, rename it over the
/// target, fsync the directory. A reader (or a process started after a crash or power loss) sees
/// either the old file or the complete new one, never a half-written file under the final name.
///
/// The temporary is `<path>.tmp.<pid>.<random>` in the same directory as `path` (rename is atomic
/// only within one file system). A process killed while writing can leave such a temporary behind;
/// it is never read by csqmi and may be deleted (docs/reliability.md).
#include <fstream>
#include <functional>
#include <string>

namespace csqmi {

/// Writes `path` atomically: `write` fills a binary stream opened on a temporary file in the same
/// directory; on success the temporary is flushed, fsynced and renamed to `path`, and the directory
/// is fsynced so that the rename itself survives a power loss. If `write` throws or the stream
/// fails, the temporary is removed, the exception propagates (IoError for stream or fsync
/// failures), and any existing file at `path` is left as it was.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// For writers that need a file name (e.g. third-party libraries): `write` receives the path of a
/// temporary file to create; when `write` returns normally the temporary is fsynced, renamed to
/// `path` and the directory fsynced. An IoError if `write` did not create the temporary.
void writeFileAtomicallyVia(const std::string& path,
                            const std::function<void(const std::string& tmp_path)>& write);

/// True if `name` (a file name or path) has the form of a temporary left by the two functions
/// above (`<final name>.tmp.<pid>.<random>`), e.g. after a process was killed while writing.
[[nodiscard]] bool isAtomicTemporaryName(const std::string& name);

}  // namespace csqmi
