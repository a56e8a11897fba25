#include "engine/vision/io/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "engine/runtime/report.h"

namespace rir {
namespace {

const char* DepthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit";
    case CV_16S:
      return "16-bit signed";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
    default:
      return "unknown bit depth";
  }
}

std::string Describe(const cv::Mat& m) {
  std::ostringstream os;
  os << m.cols << "x" << m.rows << " " << DepthName(m.depth()) << " with "
     << m.channels() << " channel" << (m.channels() == 1 ? "" : "s");
  return os.str();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    if (std::tolower(s[s.size() - suffix.size() + i]) != suffix[i]) {
      return false;
    }
  }
  return true;
}

StatusOr<cv::Mat> Decode(const std::string& path, int flags) {
  RIR_ASSIGN_OR_RETURN(std::string bytes, ReadImageBytes(path));
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         bytes.data());
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    return DataLossError(path + ": cannot decode image: " + e.what());
  }
  if (image.empty()) {
    return DataLossError(path + ": cannot decode image (" +
                         std::to_string(bytes.size()) +
                         " bytes; corrupt or not an image)");
  }
  return image;
}

Status CheckSize(const std::string& path, const cv::Mat& m, ImageSize want,
                 const char* what) {
  if ((want.width > 0 && m.cols != want.width) ||
      (want.height > 0 && m.rows != want.height)) {
    return InvalidArgumentError(
        path + ": " + what + " is " + std::to_string(m.cols) + "x" +
        std::to_string(m.rows) + ", expected " + std::to_string(want.width) +
        "x" + std::to_string(want.height));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::string> ReadImageBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    // Say why when the name is there but cannot be opened (a symlink loop,
    // a frame linked to itself, no permission).
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (st.type() == std::filesystem::file_type::not_found) {
      return NotFoundError(path + ": no such image file");
    }
    return NotFoundError(path + ": cannot open image file" +
                         (ec ? ": " + ec.message() : std::string()));
  }
  std::string bytes((std::istreambuf_iterator<char>(in)),
                    std::istreambuf_iterator<char>());
  if (bytes.empty()) return DataLossError(path + ": image file is empty");
  static const char kPngMagic[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) {
    const size_t tail = std::min<size_t>(bytes.size(), 8);
    const std::string problem =
        PngEndProblem(bytes.data() + bytes.size() - tail, tail, bytes.size());
    if (!problem.empty()) return DataLossError(path + ": " + problem);
  }
  return bytes;
}

std::string PngEndProblem(const char* tail, size_t tail_size,
                          uint64_t file_size) {
  static const char kIend[] = "IEND\xae\x42\x60\x82";
  // The smallest complete PNG: signature (8) + IEND chunk (12).
  if (file_size >= 8 + 12 && tail_size >= 8 &&
      std::memcmp(tail + tail_size - 8, kIend, 8) == 0) {
    return "";
  }
  return "truncated PNG (" + std::to_string(file_size) +
         " bytes, no IEND end chunk)";
}

StatusOr<cv::Mat> ReadColorImage(const std::string& path, ImageSize expected) {
  RIR_ASSIGN_OR_RETURN(cv::Mat image, Decode(path, cv::IMREAD_UNCHANGED));
  if (image.depth() != CV_8U) {
    return InvalidArgumentError(path + ": colour image is " + Describe(image) +
                                ", expected 8-bit colour");
  }
  cv::Mat bgr;
  switch (image.channels()) {
    case 1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      bgr = image;
      break;
    case 4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      return InvalidArgumentError(path + ": colour image is " +
                                  Describe(image) + ", expected 3 channels");
  }
  RIR_RETURN_IF_ERROR(CheckSize(path, bgr, expected, "colour image"));
  return bgr;
}

StatusOr<cv::Mat> ReadUint16Image(const std::string& path, ImageSize expected) {
  RIR_ASSIGN_OR_RETURN(cv::Mat image, Decode(path, cv::IMREAD_UNCHANGED));
  if (image.depth() != CV_16U || image.channels() != 1) {
    return InvalidArgumentError(path + ": image is " + Describe(image) +
                                ", expected 16-bit with 1 channel");
  }
  RIR_RETURN_IF_ERROR(CheckSize(path, image, expected, "16-bit image"));
  return image;
}

cv::Mat DepthToMetres(const cv::Mat& stored, double units_per_metre,
                      int invalid_value) {
  cv::Mat metres;
  stored.convertTo(metres, CV_32F, 1.0 / units_per_metre);
  if (invalid_value > 0) metres.setTo(0.0f, stored == invalid_value);
  return metres;
}

StatusOr<cv::Mat> ReadDepthImage(const std::string& path,
                                 double units_per_metre, ImageSize expected,
                                 int invalid_value) {
  if (!(units_per_metre > 0)) {
    return InvalidArgumentError(path + ": depth scale " +
                                std::to_string(units_per_metre) +
                                " units per metre must be > 0");
  }
  StatusOr<cv::Mat> stored = ReadUint16Image(path, expected);
  if (!stored.ok()) return stored.status().WithContext("depth");
  return DepthToMetres(*stored, units_per_metre, invalid_value);
}

StatusOr<cv::Mat> ReadLabelImage(const std::string& path, ImageSize expected) {
  RIR_ASSIGN_OR_RETURN(cv::Mat image, Decode(path, cv::IMREAD_UNCHANGED));
  if ((image.depth() != CV_16U && image.depth() != CV_8U) ||
      image.channels() != 1) {
    return InvalidArgumentError(path + ": label image is " + Describe(image) +
                                ", expected 16-bit (or 8-bit) with 1 channel");
  }
  RIR_RETURN_IF_ERROR(CheckSize(path, image, expected, "label image"));
  cv::Mat ids;
  image.convertTo(ids, CV_32S);
  return ids;
}

Status WriteImageAtomically(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  std::vector<int> params;
  const bool png = EndsWith(path, ".png");
  // Level 1 keeps writing fast; the size gain of higher levels is small
  // on noisy sensor images.
  if (png) params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  if (EndsWith(path, ".jpg") || EndsWith(path, ".jpeg")) {
    params = {cv::IMWRITE_JPEG_QUALITY, 95};
  }
  try {
    if (!cv::imencode(png ? ".png" : path.substr(path.rfind('.')), image, bytes,
                      params)) {
      return InvalidArgumentError(path + ": cannot encode " + Describe(image));
    }
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(path + ": cannot encode " + Describe(image) +
                                ": " + e.what());
  }
  return WriteFileAtomically(
      path,
      std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Status WriteColorImage(const std::string& path, const cv::Mat& color_bgr) {
  if (color_bgr.type() != CV_8UC3) {
    return InvalidArgumentError(path + ": colour to write is " +
                                Describe(color_bgr) + ", expected 8-bit BGR");
  }
  return WriteImageAtomically(path, color_bgr);
}

Status WriteDepthImage(const std::string& path, const cv::Mat& depth_m,
                       double units_per_metre) {
  if (depth_m.type() != CV_32FC1) {
    return InvalidArgumentError(path + ": depth to write is " +
                                Describe(depth_m) + ", expected 32-bit float");
  }
  if (!(units_per_metre > 0)) {
    return InvalidArgumentError(path + ": depth scale must be > 0");
  }
  cv::Mat stored(depth_m.size(), CV_16UC1);
  float max_m = 0;
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    uint16_t* out = stored.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float d = in[c];
      if (!std::isfinite(d) || d <= 0) {
        out[c] = 0;
        continue;
      }
      max_m = std::max(max_m, d);
      out[c] = static_cast<uint16_t>(
          std::min(65535.0, std::round(d * units_per_metre)));
    }
  }
  if (std::round(max_m * units_per_metre) > 65535.0) {
    return OutOfRangeError(path + ": depth " + std::to_string(max_m) +
                           " m does not fit a 16-bit PNG at " +
                           std::to_string(units_per_metre) +
                           " units per metre (max " +
                           std::to_string(65535.0 / units_per_metre) + " m)");
  }
  return WriteImageAtomically(path, stored);
}

StatusOr<std::string> EncodeLabelPng(const cv::Mat& ids,
                                     const std::string& what) {
  if (ids.type() != CV_32SC1) {
    return InvalidArgumentError(what + ": labels to write are " +
                                Describe(ids) + ", expected 32-bit integer");
  }
  double min_id = 0, max_id = 0;
  cv::minMaxLoc(ids, &min_id, &max_id);
  if (min_id < 0 || max_id > 65535) {
    return OutOfRangeError(what + ": instance ids range " +
                           std::to_string(static_cast<int64_t>(min_id)) + ".." +
                           std::to_string(static_cast<int64_t>(max_id)) +
                           " do not fit a 16-bit label PNG (0..65535)");
  }
  cv::Mat stored;
  ids.convertTo(stored, CV_16U);
  std::vector<uchar> bytes;
  // Level 1, as WriteImageAtomically: fast, and label maps compress well.
  if (!cv::imencode(".png", stored, bytes, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    return InvalidArgumentError(what + ": cannot encode " + Describe(stored));
  }
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

Status WriteLabelImage(const std::string& path, const cv::Mat& ids) {
  RIR_ASSIGN_OR_RETURN(std::string png, EncodeLabelPng(ids, path));
  return WriteFileAtomically(path, png);
}

}  // namespace rir
