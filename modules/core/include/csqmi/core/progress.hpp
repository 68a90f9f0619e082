#pragma once
/// @file A one-line progress display for long work: redrawn in place on a terminal, silent when
/// the stream is not a terminal (logs and CI stay clean).
#include <chrono>
#include <cstdio>
#include <string>

namespace csqmi {

class Progress {
 public:
  /// `total` = 0 means unknown. Draws on `stream` only when it is a terminal (or when forced).
  Progress(std::string label, size_t total, std::FILE* stream = stderr, bool force = false);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Sets the number of finished items and redraws (at most ~10 times per second).
  void update(size_t done, const std::string& detail = "");
  /// Clears the line (called by the destructor too).
  void finish();
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  std::string label_;
  size_t total_;
  std::FILE* stream_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace csqmi
