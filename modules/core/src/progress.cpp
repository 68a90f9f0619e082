#include "csqmi/core/progress.hpp"

#include <unistd.h>

namespace csqmi {

Progress::Progress(std::string label, size_t total, std::FILE* stream, bool force)
    : label_(std::move(label)),
      total_(total),
      stream_(stream),
      enabled_(force || (stream != nullptr && ::isatty(::fileno(stream)) == 1)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

Progress::~Progress() { finish(); }

void Progress::update(size_t done, const std::string& detail) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (total_ > 0) {
    const double frac = static_cast<double>(done) / static_cast<double>(total_);
    const double eta = done > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    std::fprintf(stream_, "\r\033[K%s %zu/%zu (%.0f%%) %.1fs elapsed, eta %.1fs %s", label_.c_str(),
                 done, total_, 100.0 * frac, elapsed, eta, detail.c_str());
  } else {
    std::fprintf(stream_, "\r\033[K%s %zu %.1fs %s", label_.c_str(), done, elapsed, detail.c_str());
  }
  std::fflush(stream_);
  drawn_ = true;
}

void Progress::finish() {
  if (enabled_ && drawn_) {
    std::fprintf(stream_, "\r\033[K");
    std::fflush(stream_);
    drawn_ = false;
  }
}

}  // namespace csqmi
