// LabelMe JSON (engine/vision/io/labelme.h): ParseLabelMe as the annotator
// server's upload and the place readers call it, then what is done with an
// accepted document: rasterising it (label maps of at most 4 MP, the size of
// a camera image) and writing it back, which must read back the same.

#include <cstdint>
#include <string>

#include "engine/vision/io/labelme.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using rir::fuzz::Require;
  const std::string text = rir::fuzz::Text(data, size);
  // With an expectation (the upload of one task's image) and without.
  rir::LabelMeExpectation expect{"000012.png", 64, 48};
  auto checked = rir::ParseLabelMe(text, "cam0_000012.json", expect);
  if (!checked.ok()) {
    rir::fuzz::RequireNamesFile(checked.status().ToString(),
                                "cam0_000012.json");
  }
  auto doc = rir::ParseLabelMe(text, "fuzz.json");
  if (!doc.ok()) {
    rir::fuzz::RequireNamesFile(doc.status().ToString(), "fuzz.json");
    return 0;
  }
  Require(doc->image_width > 0 && doc->image_height > 0, "positive size");
  if (static_cast<int64_t>(doc->image_width) * doc->image_height <= (1 << 22)) {
    auto raster = rir::RasterizeLabelMe(*doc, "fuzz.json");
    Require(raster.ok(), "an accepted document rasterises");
    Require(raster->ids.cols == doc->image_width &&
                raster->ids.rows == doc->image_height,
            "the label map has the document's size");
  }
  auto again = rir::ParseLabelMe(rir::FormatLabelMe(*doc), "again.json");
  Require(again.ok(), "a written document reads back");
  Require(again->shapes.size() == doc->shapes.size() &&
              again->image_width == doc->image_width &&
              again->image_height == doc->image_height,
          "a written document reads back the same");
  return 0;
}
