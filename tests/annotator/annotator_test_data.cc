#include "tests/annotator/annotator_test_data.h"

#include <opencv2/imgproc.hpp>

#include "engine/vision/io/rig_sequence_writer.h"

namespace rir::annotate::testing {

cv::Mat SyntheticColor(int camera, int tick, int width, int height) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(120 + 60 * x / width),
                    static_cast<uchar>(110 + 50 * y / height + 20 * camera),
                    static_cast<uchar>(100 + 30 * (x + y) / (width + height)));
    }
  }
  cv::rectangle(img, kBoxRect + cv::Point(4 * tick, 0), cv::Scalar(40, 40, 210),
                cv::FILLED);
  cv::circle(img, {240, 150}, 30, cv::Scalar(200, 90, 30), cv::FILLED);
  return img;
}

Status WriteSyntheticSequence(const std::string& dir,
                              const SyntheticSequence& seq) {
  Rig rig;
  for (int c = 0; c < seq.cameras; ++c) {
    Camera cam;
    cam.name = "cam" + std::to_string(c);
    cam.width = seq.width;
    cam.height = seq.height;
    cam.fx = cam.fy = 0.9 * seq.width;
    cam.cx = (seq.width - 1) / 2.0;
    cam.cy = (seq.height - 1) / 2.0;
    rig.cameras.push_back(cam);
  }
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<RigSequenceWriter> writer,
                       RigSequenceWriter::Create(dir, rig));
  InstanceTable table;
  const char* names[] = {"box", "mug", "table"};
  for (int i = 0; i < 3; ++i) {
    InstanceInfo info;
    info.id = i + 1;
    info.category = names[i];
    info.movable = i < 2;
    table.instances[info.id] = info;
  }
  RIR_RETURN_IF_ERROR(writer->WriteInstances(table));
  for (int t = 0; t < seq.frames; ++t) {
    RigFrame frame;
    frame.tick = t;
    frame.timestamp_s = t / 30.0;
    for (int c = 0; c < seq.cameras; ++c) {
      RgbdImage image;
      image.camera_index = c;
      image.color = SyntheticColor(c, t, seq.width, seq.height);
      image.depth = cv::Mat(seq.height, seq.width, CV_32FC1, cv::Scalar(1.5));
      frame.images.push_back(image);
    }
    RIR_RETURN_IF_ERROR(writer->Write(frame));
  }
  return writer->Finish();
}

}  // namespace rir::annotate::testing
