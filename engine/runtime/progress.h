#pragma once
// The live progress line of a run: "ticks done, rate, ETA" on one terminal
// line, rewritten in place (carriage return), at most ~4 times per second,
// followed by the latest node status when there is one ("| sfm: pose graph
// (at 1h02m)"; NodeContext::SetStatus), which is what moves once the
// streams have ended and a collector works alone. The CLI enables it only
// when stdout is a terminal, so pipes and CI logs stay quiet.
//
//   ProgressLine progress(stderr);
//   progress.Update(ticks_done, expected_ticks);  // per tick; throttled
//   progress.SetStatus("sfm: pose graph");        // drawn at once
//   progress.Finish();                            // clears the line

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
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
  // draw, or at the last expected tick; a throttled update's text is still
  // what the next draw (e.g. SetStatus) shows. The methods are thread-safe.
  void Update(int64_t ticks_done, int64_t expected_ticks);
  // Replaces the status shown after the ticks (one line of text) and
  // redraws at once: statuses are rare, and a throttled one could stay
  // hidden for the whole of a long stage.
  void SetStatus(const std::string& status);
  // Clears the line if anything was drawn. Idempotent.
  void Finish();

  int draws() const;

 private:
  void DrawLocked(std::chrono::steady_clock::time_point now);

  std::FILE* out_;
  double min_interval_s_;
  mutable std::mutex mu_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::string ticks_text_;  // the last Update's "ticks, rate, ETA", drawn
                            // or not
  std::string status_;      // "" or "<status> (at <run time>)"
  bool drawn_ = false;
  int draws_ = 0;
  size_t last_width_ = 0;
};

}  // namespace rir
