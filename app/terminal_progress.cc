#include "terminal_progress.h"

#include <fmt/format.h>

#include <cmath>
#include <ostream>

namespace roboplace::app {

void ProgressLine::Draw(const std::string& text) {
  if (!enabled()) return;
  *io_.err << "\r\033[K" << text << std::flush;
  drawn_ = true;
}

void ProgressLine::Clear() {
  if (drawn_) *io_.err << "\r\033[K" << std::flush;
  drawn_ = false;
}

std::string ClockText(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}

}  // namespace roboplace::app
