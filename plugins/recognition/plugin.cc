// Entry points of librir_recognition.so (see engine/runtime/plugin_abi.h).

#include <map>
#include <mutex>

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/place/place_manifest.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {

StatusOr<std::shared_ptr<const TestPlace>> SharedTestPlace(
    const std::string& dir) {
  static std::mutex mu;
  static std::map<std::string, std::weak_ptr<const TestPlace>> loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (std::shared_ptr<const TestPlace> p = loaded[dir].lock()) return p;
  RIR_ASSIGN_OR_RETURN(std::shared_ptr<const TestPlace> p,
                       LoadTestPlace(dir, TestPlaceOptions{}));
  loaded[dir] = p;
  return p;
}

StatusOr<std::shared_ptr<const PlaceBackground>> SharedPlaceBackground(
    const std::string& dir) {
  static std::mutex mu;
  static std::map<std::string, std::weak_ptr<const PlaceBackground>> loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (std::shared_ptr<const PlaceBackground> p = loaded[dir].lock()) return p;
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
  loaded[dir] = p;
  return std::shared_ptr<const PlaceBackground>(std::move(p));
}

}  // namespace rir::recognition

RIR_PLUGIN(
    "recognition: the testing phase (localisation, background subtraction, "
    "object recognition, conservative propagation)") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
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
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterLocalize(registry));
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterLabelFrames(registry));
  RIR_RETURN_IF_ERROR(
      rir::recognition::RegisterConservativePropagation(registry));
  RIR_RETURN_IF_ERROR(rir::recognition::RegisterWriteTestRun(registry));
  return rir::Status::Ok();
}
