// rir place info PLACE | rir place export PLACE DIR | rir place fold PLACE
// --run OUT — what a place directory holds (design §6: the training outputs
// and the place model of paper §5), its object clusters and boxes as PLY
// files for viewing, and the answers to a test run's annotation requests
// folded into it.

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "engine/vision/place/fold_answers.h"
#include "engine/vision/place/place_manifest.h"
#include "engine/vision/place/place_summary.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

namespace fs = std::filesystem;

constexpr char kUsage[] =
    "usage: rir place info PLACE\n"
    "       rir place export PLACE DIR\n"
    "       rir place fold PLACE --run OUT [--answers BUNDLE] [--sequence "
    "SEQ]\n"
    "  info    what the place directory holds: every place.yaml entry with\n"
    "          its count and size on disk, and the place model (keyframes,\n"
    "          background OctoMap, object library, dense cloud) read back\n"
    "          through its loaders; exit 1 naming the file when one is\n"
    "          missing, corrupt or of another format version\n"
    "  export  one PLY per object cluster and per object box into DIR\n"
    "          (MeshLab, CloudCompare, Open3D)\n"
    "  fold    folds the answers to a test run's annotation requests\n"
    "          (OUT/requests, answered in `rir annotate serve OUT/requests`)\n"
    "          into the place: new instances, the answered frames as\n"
    "          keyframes, new objects' models; the run's labels take the\n"
    "          answers\n";

// Bytes of a file, or of every file under a folder.
uintmax_t DiskBytes(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return fs::file_size(path, ec);
  uintmax_t total = 0;
  for (fs::recursive_directory_iterator it(path, ec), end; !ec && it != end;
       it.increment(ec)) {
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  }
  return total;
}

std::string HumanBytes(uintmax_t bytes) {
  char text[32];
  if (bytes >= (1u << 30)) {
    std::snprintf(text, sizeof(text), "%.2f GiB", bytes / double(1u << 30));
  } else if (bytes >= (1u << 20)) {
    std::snprintf(text, sizeof(text), "%.1f MiB", bytes / double(1u << 20));
  } else {
    std::snprintf(text, sizeof(text), "%.1f KiB", bytes / 1024.0);
  }
  return text;
}

int Info(int argc, char** argv) {
  std::vector<std::string> paths;
  ArgParser args("place info", "place info PLACE",
                 "Prints what a place directory holds and checks every file "
                 "it lists.");
  args.Positionals("PLACE", 1, 1, &paths, "place directory (place.yaml)");
  if (std::optional<int> code = args.Parse(argc, argv)) return *code;
  const std::string& dir = paths[0];
  StatusOr<PlaceManifestFile> place = ReadPlaceManifest(dir);
  if (!place.ok()) {
    std::cerr << "rir place info: " << place.status() << "\n";
    return kExitRunFailed;
  }
  std::printf("place:          %s\n", dir.c_str());
  std::printf("format version: %d%s\n", place->format_version,
              place->format_version < kPlaceFormatVersion
                  ? " (no place model: graphs/build_place_model.yaml adds it)"
                  : "");
  std::printf("made by:        %s\n", place->made_by.c_str());
  if (!place->sequence.empty()) {
    std::printf("sequence:       %s\n", place->sequence.c_str());
  }
  std::printf("entries:        %zu\n", place->entries.size());
  int problems = 0;
  for (const PlaceEntry& e : place->entries) {
    StatusOr<std::string> path = place->Require(e.name);
    if (!path.ok()) {
      std::cerr << "rir place info: " << path.status() << "\n";
      ++problems;
      continue;
    }
    std::printf("  %-18s %-28s %10s  %s%s\n", e.name.c_str(),
                (e.path + (e.is_dir ? "/" : "")).c_str(),
                HumanBytes(DiskBytes(*path)).c_str(),
                e.count >= 0 ? (std::to_string(e.count) + "  ").c_str() : "",
                e.made_by.c_str());
  }
  // The place model, read back through its loaders (the same code testing
  // uses): a corrupt or other-version file is named here.
  std::vector<std::string> lines;
  Status model = SummarisePlaceModel(*place, &lines);
  for (const std::string& line : lines) std::printf("%s\n", line.c_str());
  if (!model.ok()) {
    std::cerr << "rir place info: " << model << "\n";
    ++problems;
  }
  return problems == 0 ? kExitOk : kExitRunFailed;
}

int Export(int argc, char** argv) {
  std::vector<std::string> paths;
  ArgParser args("place export", "place export PLACE DIR",
                 "Writes one PLY per object cluster and per object box of the "
                 "place's object library into DIR.");
  args.Positionals("PLACE DIR", 2, 2, &paths,
                   "place directory and output folder");
  if (std::optional<int> code = args.Parse(argc, argv)) return *code;
  StatusOr<PlaceManifestFile> place = ReadPlaceManifest(paths[0]);
  if (!place.ok()) {
    std::cerr << "rir place export: " << place.status() << "\n";
    return kExitRunFailed;
  }
  StatusOr<int64_t> files = ExportPlaceModel(*place, paths[1]);
  if (!files.ok()) {
    std::cerr << "rir place export: " << files.status() << "\n";
    return kExitRunFailed;
  }
  std::printf("rir place export: %lld PLY files in %s\n",
              static_cast<long long>(*files), paths[1].c_str());
  return kExitOk;
}

int Fold(int argc, char** argv) {
  std::vector<std::string> paths;
  FoldOptions o;
  ArgParser args("place fold", "place fold PLACE --run OUT",
                 "Folds the answered annotation requests of test run OUT "
                 "into PLACE (engine/vision/place/fold_answers.h).");
  args.Positionals("PLACE", 1, 1, &paths, "place directory (place.yaml)");
  args.Option("run", "OUT", &o.run,
              "the test run folder (graphs/test.yaml's output)");
  args.Option("answers", "BUNDLE", &o.answers,
              "the answered request bundle (default OUT/requests)");
  args.Option("sequence", "SEQ", &o.sequence,
              "the test sequence (default: the bundle's source)");
  if (std::optional<int> code = args.Parse(argc, argv)) return *code;
  if (o.run.empty()) {
    std::cerr << "rir place fold: --run OUT is required\n";
    return kExitUsage;
  }
  o.place = paths[0];
  StatusOr<FoldResult> r = FoldAnswers(o);
  if (!r.ok()) {
    std::cerr << "rir place fold: " << r.status() << "\n";
    return kExitRunFailed;
  }
  std::printf(
      "rir place fold: %d of %d requested views answered (%d unanswered, %d "
      "on flagged frames); %d answers confirm known instances, %zu new "
      "instances",
      r->answered_views, r->tasks, r->unanswered_views, r->flagged_views,
      r->confirmed, r->new_ids.size());
  for (size_t i = 0; i < r->new_ids.size(); ++i) {
    std::printf("%s%d", i == 0 ? " (ids " : ", ", r->new_ids[i]);
  }
  std::printf(
      "%s; %d known objects found in answers the run had not "
      "labelled as them; %zu object models moved",
      r->new_ids.empty() ? "" : ")", r->relocated, r->moved_ids.size());
  for (size_t i = 0; i < r->moved_ids.size(); ++i) {
    std::printf("%s%d", i == 0 ? " (ids " : ", ", r->moved_ids[i]);
  }
  std::printf("%s; %d keyframes and %d object models added to %s\n",
              r->moved_ids.empty() ? "" : ")", r->keyframes_added,
              r->objects_added, o.place.c_str());
  return kExitOk;
}

}  // namespace

int CmdPlace(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" ||
      std::string(argv[1]) == "-h") {
    (argc < 2 ? std::cerr : std::cout) << kUsage;
    return argc < 2 ? kExitUsage : kExitOk;
  }
  const std::string sub = argv[1];
  if (sub == "info") return Info(argc - 1, argv + 1);
  if (sub == "export") return Export(argc - 1, argv + 1);
  if (sub == "fold") return Fold(argc - 1, argv + 1);
  std::cerr << "rir place: unknown subcommand '" << sub
            << "' (info, export or fold)\n"
            << kUsage;
  return kExitUsage;
}

}  // namespace rir::cli
