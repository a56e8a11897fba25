#include "engine/runtime/trace.h"

#include <nlohmann/json.hpp>
#include <set>

#include "engine/runtime/report.h"

namespace rir {

void TraceRecorder::Add(TraceEvent event) {
  std::lock_guard<std::mutex> lock(mu_);
  events_.push_back(std::move(event));
}

size_t TraceRecorder::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return events_.size();
}

std::vector<TraceEvent> TraceRecorder::events() const {
  std::lock_guard<std::mutex> lock(mu_);
  return events_;
}

std::string TraceRecorder::ToJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  nlohmann::json list = nlohmann::json::array();
  std::set<int> threads;
  for (const TraceEvent& e : events_) {
    nlohmann::json event = {
        {"name", e.name},   {"cat", e.call},        {"ph", "X"},
        {"ts", e.start_us}, {"dur", e.duration_us}, {"pid", 1},
        {"tid", e.thread}};
    nlohmann::json args = {{"call", e.call}};
    if (e.tick >= 0) args["tick"] = e.tick;
    event["args"] = std::move(args);
    list.push_back(std::move(event));
    threads.insert(e.thread);
  }
  // Names make the thread rows readable in the viewers.
  for (int t : threads) {
    list.push_back({{"name", "thread_name"},
                    {"ph", "M"},
                    {"pid", 1},
                    {"tid", t},
                    {"args",
                     {{"name", t == 0 ? std::string("main")
                                      : "worker " + std::to_string(t)}}}});
  }
  nlohmann::json doc = {{"traceEvents", std::move(list)},
                        {"displayTimeUnit", "ms"}};
  return doc.dump() + "\n";
}

Status TraceRecorder::Write(const std::string& path) const {
  Status status = WriteFileAtomically(path, ToJson());
  return status.ok() ? status : status.WithContext("writing trace " + path);
}

}  // namespace rir
