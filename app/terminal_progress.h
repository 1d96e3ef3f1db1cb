// Progress on a terminal: one status line on the error stream, redrawn in place and erased when
// done. Nothing is drawn when the stream is not a terminal (piped output stays clean).
//
// Usage:
//   ProgressLine line(io);
//   line.Draw(fmt::format("sweep {}/{}", done, total));  // each update
//   // the line is erased when `line` goes out of scope (or on Clear()).
#pragma once

#include <string>

#include "cli.h"

namespace roboplace::app {

class ProgressLine {
 public:
  explicit ProgressLine(const Io& io) : io_(io) {}
  ~ProgressLine() { Clear(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// True when lines are drawn (io.err is a terminal).
  bool enabled() const { return io_.err_is_terminal; }
  /// Replaces the line with `text`; nothing when not enabled.
  void Draw(const std::string& text);
  /// Erases the line if one was drawn.
  void Clear();

 private:
  const Io& io_;
  bool drawn_ = false;
};

/// m:ss, or h:mm:ss from an hour; "--:--" for a negative or non-finite time.
std::string ClockText(double seconds);

}  // namespace roboplace::app
