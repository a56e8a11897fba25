#pragma once
// Image I/O at the border between disk formats and the in-memory conventions
// of types.h: colour BGR8, depth CV_32F metres (0 = invalid), labels CV_32S
// instance ids (0 = no label).
//
// Every reader checks what it gets and fails with a status that names the
// file and says what is wrong (missing, truncated, not decodable, wrong bit
// depth, wrong channel count, wrong size). Readers never return an empty
// image with an OK status. Every writer writes atomically (encode in memory,
// write a temp file, rename), so an interrupted run leaves no half image.

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "engine/runtime/status.h"

namespace rir {

// Expected size of an image; 0 means "any".
struct ImageSize {
  int width = 0;
  int height = 0;
};

// Reads the raw bytes of `path`: kNotFound if it does not exist, kDataLoss
// if a PNG lacks its end chunk (truncated download or interrupted write).
StatusOr<std::string> ReadImageBytes(const std::string& path);

// "" when the last bytes `tail` (8 or more, fewer only for a shorter file)
// of a PNG file of `file_size` bytes are its IEND end chunk, else
// "truncated PNG (N bytes, no IEND end chunk)". libpng decodes a cut file
// into a partly grey image with only a warning, so this is the check.
std::string PngEndProblem(const char* tail, size_t tail_size,
                          uint64_t file_size);

// Colour PNG/JPG/PPM -> CV_8UC3 BGR. Grey images are expanded to three
// channels, alpha is dropped; 16-bit colour is refused (kInvalidArgument).
StatusOr<cv::Mat> ReadColorImage(const std::string& path,
                                 ImageSize expected = {});

// A single-channel 16-bit PNG as stored (CV_16UC1), no unit conversion.
// 8-bit or multi-channel files are refused.
StatusOr<cv::Mat> ReadUint16Image(const std::string& path,
                                  ImageSize expected = {});

// 16-bit depth PNG -> CV_32FC1 metres: metres = value / units_per_metre
// (1000 for millimetres, 5000 for TUM). Stored 0 stays 0 (invalid); stored
// values equal to `invalid_value` (e.g. 65535 in 7-Scenes) become 0 too
// when invalid_value > 0.
StatusOr<cv::Mat> ReadDepthImage(const std::string& path,
                                 double units_per_metre,
                                 ImageSize expected = {},
                                 int invalid_value = 0);

// Converts stored 16-bit depth (CV_16UC1) to metres, as ReadDepthImage.
cv::Mat DepthToMetres(const cv::Mat& stored, double units_per_metre,
                      int invalid_value = 0);

// Label PNG (16-bit, or 8-bit for datasets that store them so) -> CV_32SC1.
StatusOr<cv::Mat> ReadLabelImage(const std::string& path,
                                 ImageSize expected = {});

// Writes CV_8UC3 BGR colour; the format follows the extension (.png, .jpg).
Status WriteColorImage(const std::string& path, const cv::Mat& color_bgr);

// Writes CV_32FC1 metres as 16-bit PNG with round(metres * units_per_metre).
// Non-finite and non-positive depths are written as 0 (invalid). A depth
// that does not fit in 16 bits is kOutOfRange (the message names the file,
// the largest depth and the largest storable depth) rather than a silent
// wrap-around.
Status WriteDepthImage(const std::string& path, const cv::Mat& depth_m,
                       double units_per_metre);

// Writes CV_32SC1 ids as 16-bit PNG; ids outside [0, 65535] are kOutOfRange.
Status WriteLabelImage(const std::string& path, const cv::Mat& ids);
// The bytes WriteLabelImage writes, for encoding on worker threads and
// writing later (LabelMapWriter::WriteEncoded); `what` names the image in
// errors.
StatusOr<std::string> EncodeLabelPng(const cv::Mat& ids,
                                     const std::string& what);

// Encodes `image` by the extension of `path` and writes it atomically.
Status WriteImageAtomically(const std::string& path, const cv::Mat& image);

}  // namespace rir
