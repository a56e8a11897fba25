#include "plugins/baselines/baselines_nodes.h"

namespace rir::baselines {

void AddBaselinePorts(NodeContract& c) {
  AddViewPorts(c);
  AddTrainingPorts(c);
  c.Output(kBaselineArtifacts.Spec().Artifacts({"labels", "instances"}));
}

StatusOr<BaselineRun> OpenBaselineRun(NodeContext& ctx,
                                      const TrainingSetOptions& train,
                                      const std::string& output_dir,
                                      const std::string& made_by) {
  BaselineRun run;
  RIR_ASSIGN_OR_RETURN(run.test, CollectViews(ctx));
  RIR_ASSIGN_OR_RETURN(run.train, TrainingSet::Open(ctx, train));
  RIR_ASSIGN_OR_RETURN(run.writer,
                       LabelMapWriter::Open(output_dir, run.test.camera_names,
                                            made_by, "output_dir"));
  return run;
}

Status FinishBaselineRun(NodeContext& ctx, BaselineRun& run) {
  ctx.AddCounter("images", static_cast<double>(run.test.views.size()));
  ctx.AddCounter("training_cache_misses",
                 static_cast<double>(run.train->cache_misses()));
  int64_t stale = 0;
  RIR_ASSIGN_OR_RETURN(ArtifactList files,
                       run.writer.Finish(run.train->instances(), &stale));
  ctx.AddCounter("stale_maps_removed", static_cast<double>(stale));
  return ctx.Emit(kBaselineArtifacts, std::move(files));
}

}  // namespace rir::baselines
