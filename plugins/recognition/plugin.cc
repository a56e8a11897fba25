// Entry points of librir_recognition.so (see engine/runtime/plugin_abi.h).

#include <map>
#include <mutex>

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/place/place_manifest.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {

namespace {

// The T of `dir`, loaded by `load` once per process while a node holds it
// (the nodes of one run share it; a later run of the process loads anew).
template <typename T, typename Load>
StatusOr<std::shared_ptr<const T>> SharedPerDir(const std::string& dir,
                                                Load&& load) {
  static std::mutex mu;
  static std::map<std::string, std::weak_ptr<const T>> loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (std::shared_ptr<const T> p = loaded[dir].lock()) return p;
  RIR_ASSIGN_OR_RETURN(std::shared_ptr<const T> p, load());
  loaded[dir] = p;
  return p;
}

StatusOr<std::shared_ptr<const PlaceBackground>> LoadPlaceBackground(
    const std::string& dir) {
  RIR_ASSIGN_OR_RETURN(const PlaceManifestFile manifest,
                       ReadPlaceManifest(dir));
  const std::string hint = "graphs/build_place_model.yaml builds it";
  RIR_ASSIGN_OR_RETURN(const std::string bt,
                       manifest.Require("background", hint));
  RIR_ASSIGN_OR_RETURN(const std::string labels,
                       manifest.Require("background_labels", hint));
  auto p = std::make_shared<PlaceBackground>();
  RIR_ASSIGN_OR_RETURN(p->model, LoadBackground(bt, labels));
  p->renderer = std::make_unique<BackgroundRenderer>(p->model);
  return std::shared_ptr<const PlaceBackground>(std::move(p));
}

}  // namespace

StatusOr<std::shared_ptr<const TestPlace>> SharedTestPlace(
    const std::string& dir, std::optional<double> keyframe_cache_mb) {
  TestPlaceOptions options;
  if (keyframe_cache_mb) options.keyframe_cache_mb = *keyframe_cache_mb;
  RIR_ASSIGN_OR_RETURN(std::shared_ptr<const TestPlace> place,
                       SharedPerDir<TestPlace>(
                           dir, [&] { return LoadTestPlace(dir, options); }));
  // Already loaded by an earlier node: the cache takes this budget.
  if (keyframe_cache_mb && place->keyframes.cache) {
    place->keyframes.cache->SetBudgetMb(*keyframe_cache_mb);
  }
  return place;
}

StatusOr<std::shared_ptr<const PlaceBackground>> SharedPlaceBackground(
    const std::string& dir) {
  return SharedPerDir<PlaceBackground>(
      dir, [&] { return LoadPlaceBackground(dir); });
}

}  // namespace rir::recognition

RIR_PLUGIN(
    "recognition: the testing phase (localisation, background subtraction, "
    "object recognition, conservative propagation)") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  RIR_RETURN_IF_ERROR(registry.types().Register(
      {rir::TypeKey<rir::recognition::FeaturedFrame>(),
       "a test rig frame with the lifted SIFT of every camera", nullptr,
       nullptr}));
  RIR_RETURN_IF_ERROR(registry.types().Register(
      {rir::TypeKey<rir::recognition::LocalizedFrame>(),
       "a test rig frame with its refined pose", nullptr, nullptr}));
  RIR_RETURN_IF_ERROR(registry.types().Register(
      {rir::TypeKey<rir::recognition::LabelledFrame>(),
       "a localised test frame with its labels before propagation", nullptr,
       nullptr}));
  RIR_RETURN_IF_ERROR(registry.types().Register(
      {rir::TypeKey<rir::recognition::TestFrameResult>(),
       "a labelled test frame", nullptr, nullptr}));
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterExtractFeatures(registry));
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterLocalize(registry));
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterLabelFrames(registry));
  RIR_RETURN_IF_ERROR(
      rir::recognition::RegisterConservativePropagation(registry));
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterWriteTestRun(registry));
  return rir::Status::Ok();
}
