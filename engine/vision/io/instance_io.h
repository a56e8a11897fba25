#pragma once
// instances.yaml (design §5), the instance table:
//
//   instances:
//     - id: 1                      # as in the label maps, 1..65535
//       category: chair
//       movable: true
//       status: static             # optional, test ground truth only:
//                                  # static|moved|removed|new
//       color_bgr: [40, 200, 90]   # optional display colour
//
// Ids must be unique and fit the 16-bit label PNGs. A missing colour gets
// DefaultInstanceColor(id), so tables written by hand display consistently.

#include <string>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

StatusOr<InstanceTable> ParseInstanceTable(const std::string& text,
                                           const std::string& source);
StatusOr<InstanceTable> ReadInstanceTable(const std::string& path);
std::string FormatInstanceTable(const InstanceTable& table);
Status WriteInstanceTable(const InstanceTable& table, const std::string& path);

// A well-spread, deterministic display colour for an id (golden-ratio hue).
cv::Vec3b DefaultInstanceColor(int32_t id);

}  // namespace rir
