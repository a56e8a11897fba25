// graphs/train.yaml on the demo place (320x240, every 3rd frame), as a user
// runs it: an uninterrupted run, and a run killed with SIGKILL at three
// points and resumed each time with --resume:
//  1. during the SfM stage (keypoints and PanoramicSfm, before SfM's cache
//     entry exists; the time is taken from the uninterrupted run);
//  2. right after SfM (its cache entry appeared);
//  3. during propagation (label maps are being written, summary.txt is not
//     there yet).
// The last resume completes; then every file of the output folder is byte
// for byte the uninterrupted run's (run_report.json aside, and the SfM
// report's "time_s" timings), no
// temp file is left, and the resume reused SfM, view selection, annotation
// and association instead of computing them.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

#include "tests/test_files.h"

namespace rir::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Drops every "time_s" member: the SfM report's stage timings differ
// between any two runs.
void DropTimes(nlohmann::json* j) {
  if (j->is_object()) {
    j->erase("time_s");
    for (auto& [key, value] : j->items()) DropTimes(&value);
  } else if (j->is_array()) {
    for (auto& value : *j) DropTimes(&value);
  }
}

// Relative path -> contents of every regular file under `dir` (the run
// report left out, the SfM report without its timings).
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(dir)) {
    if (!f.is_regular_file()) continue;
    const std::string rel = fs::relative(f.path(), dir).generic_string();
    if (rel == "run_report.json") continue;
    out[rel] = FileText(f.path());
    if (f.path().filename() == "report.json") {
      nlohmann::json j = nlohmann::json::parse(out[rel], nullptr, false);
      DropTimes(&j);
      out[rel] = j.dump(1);
    }
  }
  return out;
}

int CountEntries(const fs::path& cache) {
  int n = 0;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(cache, ec)) {
    n += f.path().extension() == ".rirc";
  }
  return n;
}

bool AnyLabelMap(const fs::path& place) {
  std::error_code ec;
  if (!fs::is_directory(place / "labels", ec)) return false;
  for (const auto& f : fs::recursive_directory_iterator(place / "labels", ec)) {
    if (f.path().extension() == ".png") return true;
  }
  return false;
}

class Child {
 public:
  // Starts `rir ARGS`, stdout and stderr to `log`.
  Child(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> argv = {RIR_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> raw;
    for (std::string& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    start_ = Clock::now();
    if (posix_spawn(&pid_, raw[0], &actions, nullptr, raw.data(), environ) !=
        0) {
      pid_ = -1;
    }
    posix_spawn_file_actions_destroy(&actions);
  }
  bool started() const { return pid_ > 0; }
  double Elapsed() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  // Polls `done` every 20 ms until it holds (true) or the run ends (false).
  bool WaitFor(const std::function<bool()>& done) {
    while (!done()) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  int Wait() {
    if (pid_ > 0) {
      int status = 0;
      waitpid(pid_, &status, 0);
      exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      pid_ = -1;
    }
    return exit_;
  }
  ~Child() { Kill(); }

 private:
  pid_t pid_ = -1;
  int exit_ = -1;
  Clock::time_point start_;
};

TEST(ResumeKillTest, KilledThreeTimesResumesToTheSameBytes) {
  const fs::path root =
      fs::temp_directory_path() / ("rir_resume_" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path seq = root / "seq";
  {
    Child sim({"sim", "demo", "--phase", "train", "--resolution", "320x240",
               "--out", seq.string()},
              root / "sim.log");
    ASSERT_EQ(sim.Wait(), 0) << FileText(root / "sim.log");
  }
  const std::string graph = std::string(RIR_GRAPHS) + "/train.yaml";
  auto args = [&](const fs::path& out, bool resume) {
    std::vector<std::string> a = {"run",       graph,
                                  "--set",     "input=" + seq.string(),
                                  "--set",     "output=" + out.string(),
                                  "--set",     "stride=3",
                                  "--threads", "2"};
    if (resume) a.push_back("--resume");
    return a;
  };

  // The uninterrupted run; its SfM entry's arrival times the first kill.
  const fs::path ref = root / "ref";
  const fs::path ref_cache = root / "ref.rir-cache";
  double sfm_done_s = 0, full_s = 0;
  {
    Child run(args(ref, false), root / "ref.log");
    ASSERT_TRUE(run.started());
    ASSERT_TRUE(run.WaitFor([&] { return CountEntries(ref_cache) > 0; }))
        << FileText(root / "ref.log");
    sfm_done_s = run.Elapsed();
    ASSERT_EQ(run.Wait(), 0) << FileText(root / "ref.log");
    full_s = run.Elapsed();
  }
  const fs::path out = root / "out";
  const fs::path cache = root / "out.rir-cache";

  // 1. During SfM. The kill is timed by the reference run, which may have
  // run slower (other tests share the machine): when SfM has already
  // stored its entry at the kill, the try is discarded and repeated
  // earlier.
  bool killed_during_sfm = false;
  for (double fraction : {0.6, 0.3, 0.15, 0.05}) {
    Child run(args(out, true), root / "kill1.log");
    ASSERT_TRUE(run.WaitFor([&] {
      return run.Elapsed() > fraction * sfm_done_s || CountEntries(cache) > 0;
    })) << FileText(root / "kill1.log");
    killed_during_sfm = CountEntries(cache) == 0;
    run.Kill();
    if (killed_during_sfm) break;
    fs::remove_all(out);
    fs::remove_all(cache);
  }
  ASSERT_TRUE(killed_during_sfm)
      << "SfM stored its entry before 5 % of the reference run's SfM time";
  // 2. Right after SfM.
  {
    Child run(args(out, true), root / "kill2.log");
    ASSERT_TRUE(run.WaitFor([&] { return CountEntries(cache) > 0; }))
        << FileText(root / "kill2.log");
    run.Kill();
    EXPECT_FALSE(fs::exists(out / "summary.txt"));
  }
  // 3. During propagation.
  {
    Child run(args(out, true), root / "kill3.log");
    ASSERT_TRUE(run.WaitFor([&] { return AnyLabelMap(out); }))
        << FileText(root / "kill3.log");
    run.Kill();
    ASSERT_FALSE(fs::exists(out / "summary.txt"))
        << "killed too late: the run had finished";
    EXPECT_NE(FileText(root / "kill3.log").find("cache: sfm reused"),
              std::string::npos)
        << FileText(root / "kill3.log");
  }
  // The resume that completes.
  double resume_s = 0;
  {
    Child run(args(out, true), root / "resume.log");
    ASSERT_EQ(run.Wait(), 0) << FileText(root / "resume.log");
    resume_s = run.Elapsed();
  }
  const std::string log = FileText(root / "resume.log");
  for (const char* node : {"sfm", "select", "annotate", "associate"}) {
    EXPECT_NE(log.find(std::string("cache: ") + node + " reused"),
              std::string::npos)
        << node << "\n"
        << log;
  }
  EXPECT_NE(log.find("cache: keypoints skipped"), std::string::npos) << log;
  EXPECT_NE(log.find("cache: propagate computed"), std::string::npos) << log;

  const auto want = Files(ref);
  const auto got = Files(out);
  std::vector<std::string> differ;
  for (const auto& [rel, bytes] : want) {
    auto it = got.find(rel);
    if (it == got.end()) {
      differ.push_back("missing: " + rel);
    } else if (it->second != bytes) {
      differ.push_back("differs: " + rel);
    }
  }
  for (const auto& [rel, bytes] : got) {
    if (want.count(rel) == 0) differ.push_back("extra: " + rel);
  }
  std::string shown;
  for (const std::string& d : differ) shown += "\n  " + d;
  EXPECT_TRUE(differ.empty()) << shown;
  EXPECT_GT(want.size(), 20u);
  std::printf("full run %.1f s (SfM entry at %.1f s), final resume %.1f s\n",
              full_s, sfm_done_s, resume_s);
  if (!HasFailure()) fs::remove_all(root);
}

}  // namespace
}  // namespace rir::testing
