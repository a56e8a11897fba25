#pragma once
// The live progress line of a run: "ticks done, rate, ETA" on one terminal
// line, rewritten in place (carriage return), at most ~4 times per second.
// The CLI enables it only when stdout is a terminal, so pipes and CI logs
// stay quiet.
//
//   ProgressLine progress(stderr);
//   progress.Update(ticks_done, expected_ticks);  // per tick; throttled
//   progress.Finish();                            // clears the line

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace rir {

// "1234/5000 ticks  56.7 ticks/s  ETA 1m06s" (without total and ETA when
// `expected_ticks` <= 0; rate omitted before any time has passed).
std::string FormatProgress(int64_t ticks_done, int64_t expected_ticks,
                           double elapsed_s);

// "42s", "1m06s", "2h03m".
std::string FormatDuration(double seconds);

class ProgressLine {
 public:
  // `out` must outlive the object; nothing is written until Update.
  explicit ProgressLine(std::FILE* out, double min_interval_s = 0.25);
  ~ProgressLine();  // calls Finish()

  // Redraws the line when at least min_interval_s passed since the last
  // draw. Not thread-safe: callers serialise.
  void Update(int64_t ticks_done, int64_t expected_ticks);
  // Clears the line if anything was drawn. Idempotent.
  void Finish();

  int draws() const { return draws_; }

 private:
  std::FILE* out_;
  double min_interval_s_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool drawn_ = false;
  int draws_ = 0;
  size_t last_width_ = 0;
};

}  // namespace rir
