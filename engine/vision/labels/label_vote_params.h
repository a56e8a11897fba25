#pragma once
// The params of a label transfer and vote (label_lookup.h: LookUpLabels,
// then MajorityVote), bound once for every node that runs one:
// annotation/PropagateLabels and baselines/WarpTrainingLabels.
//   max_relative_depth_diff  |d_transferred - d| / d, (0, 1]
//   max_color_diff           mean absolute BGR difference, [0, 255]
//   min_votes                agreeing votes a label needs, >= 1

#include "engine/runtime/param_binding.h"
#include "engine/vision/labels/label_lookup.h"

namespace rir {

template <typename O>
void BindLabelVoteParams(ParamBinding<O>& p, LookupOptions O::*lookup,
                         int O::*min_votes) {
  using L = LookupOptions;
  p.Bind("max_relative_depth_diff", Field(lookup, &L::max_relative_depth_diff),
         "warped vs target depth agreement")
      .Range(1e-4, 1.0);
  p.Bind("max_color_diff", Field(lookup, &L::max_color_diff),
         "mean absolute BGR difference")
      .Range(0.0, 255.0);
  p.Bind("min_votes", min_votes, "agreeing votes a label needs")
      .Range(1, 100000);
}

}  // namespace rir
