#include "engine/runtime/progress.h"

#include <cmath>

namespace rir {

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "?";
  int64_t s = static_cast<int64_t>(std::llround(seconds));
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof(buf), "%llds", static_cast<long long>(s));
  } else if (s < 3600) {
    std::snprintf(buf, sizeof(buf), "%lldm%02llds",
                  static_cast<long long>(s / 60),
                  static_cast<long long>(s % 60));
  } else {
    std::snprintf(buf, sizeof(buf), "%lldh%02lldm",
                  static_cast<long long>(s / 3600),
                  static_cast<long long>((s % 3600) / 60));
  }
  return buf;
}

std::string FormatProgress(int64_t ticks_done, int64_t expected_ticks,
                           double elapsed_s) {
  std::string line = std::to_string(ticks_done);
  if (expected_ticks > 0) line += "/" + std::to_string(expected_ticks);
  line += " ticks";
  if (elapsed_s > 0) {
    double rate = ticks_done / elapsed_s;
    char buf[48];
    std::snprintf(buf, sizeof(buf), "  %.1f ticks/s", rate);
    line += buf;
    if (expected_ticks > 0 && rate > 0 && ticks_done <= expected_ticks) {
      line += "  ETA " + FormatDuration((expected_ticks - ticks_done) / rate);
    }
  }
  return line;
}

ProgressLine::ProgressLine(std::FILE* out, double min_interval_s)
    : out_(out),
      min_interval_s_(min_interval_s),
      start_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() { Finish(); }

void ProgressLine::Update(int64_t ticks_done, int64_t expected_ticks) {
  std::lock_guard<std::mutex> lock(mu_);
  auto now = std::chrono::steady_clock::now();
  // The text is kept even when the draw is throttled: a later status draws
  // it, and the last tick of a run may be followed by an hour of collector
  // work under that line.
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  ticks_text_ = FormatProgress(ticks_done, expected_ticks, elapsed_s);
  const bool last = expected_ticks > 0 && ticks_done >= expected_ticks;
  if (drawn_ && !last &&
      std::chrono::duration<double>(now - last_draw_).count() <
          min_interval_s_) {
    return;
  }
  DrawLocked(now);
}

void ProgressLine::SetStatus(const std::string& status) {
  std::lock_guard<std::mutex> lock(mu_);
  auto now = std::chrono::steady_clock::now();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  status_ =
      status.empty() ? "" : status + " (at " + FormatDuration(elapsed_s) + ")";
  DrawLocked(now);
}

int ProgressLine::draws() const {
  std::lock_guard<std::mutex> lock(mu_);
  return draws_;
}

void ProgressLine::DrawLocked(std::chrono::steady_clock::time_point now) {
  std::string line = ticks_text_.empty() || status_.empty()
                         ? ticks_text_ + status_
                         : ticks_text_ + " | " + status_;
  // Pad with spaces so a shorter line fully covers the previous one.
  size_t width = line.size();
  if (width < last_width_) line.append(last_width_ - width, ' ');
  std::fprintf(out_, "\r%s", line.c_str());
  std::fflush(out_);
  last_width_ = width;
  last_draw_ = now;
  drawn_ = true;
  ++draws_;
}

void ProgressLine::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!drawn_) return;
  // Erase the whole line and return to its start (ANSI "erase in line").
  std::fprintf(out_, "\r\033[K");
  std::fflush(out_);
  drawn_ = false;
  last_width_ = 0;
}

}  // namespace rir
