// annotation/PlaceManifest — writes DIR/place.yaml (place_manifest.h) from
// the artifact records of the writers of a place directory. Its inputs are
// edges from those writers, so it runs after every file it lists: "place.yaml
// is written last" is a graph edge, and `rir validate` checks that the
// edges a place needs are there.
//
// Inputs:  FILES (side, rir.Artifacts) annotation/WriteResults' records
//          LABELS (side, rir.Artifacts) the propagated label maps and
//                 their instance table (kinds labels, instances), e.g.
//                 annotation/PropagateLabels' ARTIFACTS
//          SFM (side, rir.Artifacts, optional) the SfM folder (kind sfm,
//                 sfm/WriteSfm's ARTIFACTS)
//          TOP_VIEW (side, rir.Artifacts, optional) the top view (kind
//                 top_view, annotation/SelectViews' ARTIFACTS)
//          KEYFRAMES, BACKGROUND, OBJECTS, CLOUD (side, rir.Artifacts,
//                 optional) the place model (paper §5): the keyframe set
//                 (kind keyframes, place/SelectKeyframes), the background
//                 OctoMap and its labels (background, background_labels;
//                 background/BuildBackground), the object library (objects,
//                 objects/BuildLibrary) and the dense cloud (cloud,
//                 place/DenseCloud)
//          SEQUENCE (side, rir.FrameSequence, optional) the training
//                 frames: place.yaml `sequence:` is their folder, what
//                 `rir annotate export PLACE` makes tasks from
// Params:  path (path, required) the place directory
//          made_by how the place was made, for place.yaml
// Entries are listed in input order (FILES, LABELS, SFM, TOP_VIEW,
// KEYFRAMES, BACKGROUND, OBJECTS, CLOUD), each
// input's records in the order their writer emitted them, with paths
// relative to DIR. Fails (writing nothing) when a record lies outside DIR
// or two records share a kind.
//
// Example:
//   - name: manifest
//     type: annotation/PlaceManifest
//     inputs: {FILES: place_files, LABELS: label_files, SFM: sfm_files,
//              TOP_VIEW: top_view_file, SEQUENCE: sequence}
//     params: {path: "${output}", made_by: "graphs/train.yaml: ..."}

#include <filesystem>
#include <map>

#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/place/place_manifest.h"
#include "plugins/annotation/annotation_nodes.h"

namespace rir::annotation {
namespace {

namespace fs = std::filesystem;

// `path` relative to `dir` when it lies inside it (both made absolute and
// free of symlinks and "..", as far as they exist).
StatusOr<std::string> RelativeTo(const std::string& path,
                                 const std::string& dir) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec);
  if (ec) return InvalidArgumentError(path + ": " + ec.message());
  const fs::path d = fs::weakly_canonical(dir, ec);
  if (ec) return InvalidArgumentError(dir + ": " + ec.message());
  const fs::path rel = p.lexically_relative(d);
  if (rel.empty() || *rel.begin() == ".." || rel == ".") {
    return InvalidArgumentError(path + " is not inside the place directory " +
                                dir);
  }
  return rel.string();
}

class PlaceManifest : public Node {
 public:
  static constexpr SideIn<ArtifactList> kFiles{
      "FILES", "annotation/WriteResults' records"};
  static constexpr SideIn<ArtifactList> kLabels{
      "LABELS", "records of the label maps and instances"};
  static constexpr SideIn<ArtifactList> kSfm{"SFM", "record of the SfM folder",
                                             kOptionalPort};
  static constexpr SideIn<ArtifactList> kTopView{
      "TOP_VIEW", "record of the top view", kOptionalPort};
  static constexpr SideIn<ArtifactList> kKeyframes{
      "KEYFRAMES", "record of the keyframe set", kOptionalPort};
  static constexpr SideIn<ArtifactList> kBackground{
      "BACKGROUND", "records of the background model", kOptionalPort};
  static constexpr SideIn<ArtifactList> kObjects{
      "OBJECTS", "record of the object library", kOptionalPort};
  static constexpr SideIn<ArtifactList> kCloud{
      "CLOUD", "record of the dense labelled cloud", kOptionalPort};
  static constexpr SideIn<FrameSequence> kSequence{
      "SEQUENCE", "the training frames, for place.yaml", kOptionalPort};

  static NodeContract Contract() {
    NodeContract c("annotation/PlaceManifest",
                   "Writes place.yaml last, from the writers' file records.");
    c.Input(kFiles);
    c.Input(kLabels.Spec().Artifacts({"labels", "instances"}));
    c.Input(kSfm.Spec().Artifacts({"sfm"}));
    c.Input(kTopView.Spec().Artifacts({"top_view"}));
    c.Input(kKeyframes.Spec().Artifacts({"keyframes"}));
    c.Input(kBackground.Spec().Artifacts({"background", "background_labels"}));
    c.Input(kObjects.Spec().Artifacts({"objects"}));
    c.Input(kCloud.Spec().Artifacts({"cloud"}));
    c.Input(kSequence);
    c.params.Path("path", "", "the place directory").Required().OutputFolder();
    c.params.String("made_by", "", "how the place was made, for place.yaml");
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const Params& p = ctx.params();
    const std::string& dir = p.GetString("path");
    std::vector<PlaceEntry> entries;
    std::map<std::string, std::string> seen;  // kind -> input port
    // The records, in this order in place.yaml.
    for (const SideIn<ArtifactList>* record_port :
         {&kFiles, &kLabels, &kSfm, &kTopView, &kKeyframes, &kBackground,
          &kObjects, &kCloud}) {
      const char* port = record_port->name();
      if (!ctx.IsConnected(*record_port)) continue;
      RIR_ASSIGN_OR_RETURN(const ArtifactList* list,
                           ctx.Input<ArtifactList>(port));
      for (const Artifact& a : list->items) {
        auto [it, fresh] = seen.emplace(a.kind, port);
        if (!fresh) {
          return InvalidArgumentError(
              std::string(port) + ": a second record of kind '" + a.kind +
              "' (the first came on " + it->second + ")");
        }
        StatusOr<std::string> rel = RelativeTo(a.path, dir);
        if (!rel.ok()) {
          return rel.status().WithContext(std::string(port) + ": record '" +
                                          a.kind + "' of " + a.made_by);
        }
        entries.push_back({a.kind, *rel, a.is_dir, a.what, a.made_by, a.count});
      }
    }
    std::string sequence;
    PlaceFrames frames;
    if (ctx.IsConnected(kSequence)) {
      // Connected: a value is required (the typed Input would give nullptr).
      RIR_ASSIGN_OR_RETURN(const FrameSequence* seq,
                           ctx.Input<FrameSequence>(kSequence.name()));
      sequence = seq->path();
      if (seq->size() > 0) {
        frames.count = seq->size();
        frames.first = seq->source_index(0);
        frames.last = seq->source_index(seq->size() - 1);
      }
    }
    ctx.AddCounter("entries", static_cast<double>(entries.size()));
    return WritePlaceManifest(dir, p.GetString("made_by"), sequence, entries,
                              frames);
  }
};

}  // namespace

Status RegisterPlaceManifest(NodeRegistry& registry) {
  return registry.Register<PlaceManifest>();
}

}  // namespace rir::annotation
