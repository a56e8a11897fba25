#include "engine/vision/io/trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "engine/runtime/report.h"

namespace rir {
namespace {

// Splits a line into numbers; false when a token is not a number.
bool ParseNumbers(const std::string& line, std::vector<double>* out,
                  std::string* bad_token) {
  out->clear();
  std::istringstream is(line);
  std::string token;
  while (is >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') {
      *bad_token = token;
      return false;
    }
    out->push_back(v);
  }
  return true;
}

bool IsBlankOrComment(const std::string& line) {
  for (char c : line) {
    if (c == '#') return true;
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::string Where(const std::string& source, int line) {
  return source + ":" + std::to_string(line) + ": ";
}

}  // namespace

StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": no such file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

StatusOr<Trajectory> ParseTumTrajectory(const std::string& text,
                                        const std::string& source) {
  Trajectory trajectory;
  std::istringstream is(text);
  std::string line;
  std::vector<double> v;
  std::string bad;
  for (int line_no = 1; std::getline(is, line); ++line_no) {
    if (IsBlankOrComment(line)) continue;
    if (!ParseNumbers(line, &v, &bad)) {
      return InvalidArgumentError(Where(source, line_no) + "'" + bad +
                                  "' is not a number");
    }
    if (v.size() != 8) {
      return InvalidArgumentError(
          Where(source, line_no) + "expected 8 columns (timestamp tx ty tz " +
          "qx qy qz qw), found " + std::to_string(v.size()));
    }
    for (double x : v) {
      if (!std::isfinite(x)) {
        return InvalidArgumentError(Where(source, line_no) +
                                    "non-finite number");
      }
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-2) {
      return InvalidArgumentError(Where(source, line_no) + "quaternion norm " +
                                  std::to_string(q.norm()) + " is not 1");
    }
    if (!trajectory.entries.empty() &&
        v[0] <= trajectory.entries.back().timestamp_s) {
      char msg[160];
      std::snprintf(msg, sizeof(msg),
                    "timestamp %.6f is not after the previous one (%.6f); "
                    "timestamps must increase strictly",
                    v[0], trajectory.entries.back().timestamp_s);
      return InvalidArgumentError(Where(source, line_no) + msg);
    }
    trajectory.entries.push_back(
        {v[0], Rigid3d(q, Eigen::Vector3d(v[1], v[2], v[3]))});
  }
  return trajectory;
}

StatusOr<FrameStamps> ParseFramesTxt(const std::string& text,
                                     const std::string& source) {
  FrameStamps frames;
  std::istringstream is(text);
  std::string line;
  for (int line_no = 1; std::getline(is, line); ++line_no) {
    if (IsBlankOrComment(line)) continue;
    std::istringstream ls(line);
    long long tick = 0;
    double stamp = 0;
    std::string extra;
    const std::string where = Where(source, line_no);
    if (!(ls >> tick >> stamp) || (ls >> extra) || !std::isfinite(stamp)) {
      return InvalidArgumentError(
          where + "expected \"tick timestamp_s\", got '" + line + "'");
    }
    if (!frames.ticks.empty() && tick <= frames.ticks.back()) {
      return InvalidArgumentError(where + "tick " + std::to_string(tick) +
                                  " is not after tick " +
                                  std::to_string(frames.ticks.back()));
    }
    if (tick < 0) return InvalidArgumentError(where + "negative tick");
    if (!frames.stamps_s.empty() && !(stamp > frames.stamps_s.back())) {
      return InvalidArgumentError(
          where + "timestamp " + std::to_string(stamp) +
          " is not after the previous one; timestamps must increase "
          "strictly");
    }
    frames.ticks.push_back(tick);
    frames.stamps_s.push_back(stamp);
    frames.lines.push_back(line_no);
  }
  return frames;
}

StatusOr<Trajectory> ReadTumTrajectory(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseTumTrajectory(text, path);
}

std::string FormatTumTrajectory(const Trajectory& trajectory,
                                const std::string& header_comment) {
  std::string out;
  if (!header_comment.empty()) out += "# " + header_comment + "\n";
  out += "# timestamp tx ty tz qx qy qz qw\n";
  // Sized per line: %f prints every digit of a large value (a stamp of
  // 1e220 s, which the parser accepts, is 228 characters), and a cut line
  // would not read back.
  constexpr const char* kFormat = "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n";
  std::vector<char> line;
  for (const Trajectory::Entry& e : trajectory.entries) {
    const Eigen::Quaterniond& q = e.pose.rotation;
    const Eigen::Vector3d& t = e.pose.translation;
    const int n = std::snprintf(nullptr, 0, kFormat, e.timestamp_s, t.x(),
                                t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    if (n <= 0) continue;
    line.resize(static_cast<size_t>(n) + 1);
    std::snprintf(line.data(), line.size(), kFormat, e.timestamp_s, t.x(),
                  t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    out.append(line.data(), static_cast<size_t>(n));
  }
  return out;
}

Status WriteTumTrajectory(const Trajectory& trajectory, const std::string& path,
                          const std::string& header_comment) {
  for (size_t i = 1; i < trajectory.entries.size(); ++i) {
    if (trajectory.entries[i].timestamp_s <=
        trajectory.entries[i - 1].timestamp_s) {
      return InvalidArgumentError(path + ": pose " + std::to_string(i) +
                                  " has a timestamp not after pose " +
                                  std::to_string(i - 1));
    }
  }
  return WriteFileAtomically(path,
                             FormatTumTrajectory(trajectory, header_comment));
}

StatusOr<Eigen::MatrixXd> ParseMatrix(const std::string& text,
                                      const std::string& source, int rows,
                                      int cols) {
  Eigen::MatrixXd m(rows, cols);
  std::istringstream is(text);
  std::string line;
  std::vector<double> v;
  std::string bad;
  int row = 0;
  for (int line_no = 1; std::getline(is, line); ++line_no) {
    if (IsBlankOrComment(line)) continue;
    if (!ParseNumbers(line, &v, &bad)) {
      return InvalidArgumentError(Where(source, line_no) + "'" + bad +
                                  "' is not a number");
    }
    if (row >= rows) {
      return InvalidArgumentError(
          source + ": expected " + std::to_string(rows) + " rows of " +
          std::to_string(cols) + " numbers, found more rows");
    }
    if (static_cast<int>(v.size()) != cols) {
      return InvalidArgumentError(Where(source, line_no) + "expected " +
                                  std::to_string(cols) + " numbers, found " +
                                  std::to_string(v.size()));
    }
    for (int c = 0; c < cols; ++c) m(row, c) = v[c];
    ++row;
  }
  if (row != rows) {
    return InvalidArgumentError(source + ": expected " + std::to_string(rows) +
                                " rows of " + std::to_string(cols) +
                                " numbers, found " + std::to_string(row) +
                                " row" + (row == 1 ? "" : "s"));
  }
  if (!m.allFinite()) {
    return InvalidArgumentError(source + ": matrix has non-finite numbers");
  }
  return m;
}

StatusOr<Eigen::MatrixXd> ReadMatrixFile(const std::string& path, int rows,
                                         int cols) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseMatrix(text, path, rows, cols);
}

StatusOr<Rigid3d> PoseFromMatrix(const Eigen::Matrix4d& m,
                                 const std::string& source) {
  if (!m.allFinite()) {
    // 7-Scenes and SUN3D mark frames without a pose with -inf / nan.
    return InvalidArgumentError(source + ": pose has non-finite entries");
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() >
      1e-6) {
    return InvalidArgumentError(source +
                                ": last row of a 4x4 pose must be "
                                "0 0 0 1");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double err =
      (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3 || r.determinant() < 0) {
    return InvalidArgumentError(source +
                                ": rotation part is not a rotation "
                                "(|R R^T - I| = " +
                                std::to_string(err) + ")");
  }
  return Rigid3d::FromMatrix(m);
}

StatusOr<Rigid3d> ReadPoseMatrixFile(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd m, ReadMatrixFile(path, 4, 4));
  return PoseFromMatrix(Eigen::Matrix4d(m), path);
}

StatusOr<std::vector<Open3dLogEntry>> ReadOpen3dLog(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseOpen3dLog(text, path);
}

StatusOr<std::vector<Open3dLogEntry>> ParseOpen3dLog(const std::string& text,
                                                     const std::string& path) {
  std::istringstream is(text);
  std::vector<std::string> lines;
  std::vector<int> line_numbers;
  std::string line;
  for (int line_no = 1; std::getline(is, line); ++line_no) {
    if (IsBlankOrComment(line)) continue;
    lines.push_back(line);
    line_numbers.push_back(line_no);
  }
  if (lines.size() % 5 != 0) {
    return InvalidArgumentError(
        path +
        ": expected blocks of 5 lines (\"id id n\" and a 4x4 "
        "matrix), found " +
        std::to_string(lines.size()) + " lines");
  }
  std::vector<Open3dLogEntry> entries;
  std::vector<double> v;
  std::string bad;
  for (size_t b = 0; b < lines.size(); b += 5) {
    // Integers exactly representable in a double, so that the conversion
    // below is defined and loses nothing.
    const auto is_integer = [](double x) {
      return std::isfinite(x) && x == std::floor(x) && std::abs(x) <= 9.0e15;
    };
    if (!ParseNumbers(lines[b], &v, &bad) || v.size() != 3 ||
        !is_integer(v[0]) || !is_integer(v[1]) || !is_integer(v[2])) {
      return InvalidArgumentError(Where(path, line_numbers[b]) +
                                  "expected a header \"id id n\" of three "
                                  "integers, got '" +
                                  lines[b] + "'");
    }
    Open3dLogEntry e;
    e.id0 = static_cast<int64_t>(v[0]);
    e.id1 = static_cast<int64_t>(v[1]);
    e.count = static_cast<int64_t>(v[2]);
    std::string block;
    for (int k = 1; k <= 4; ++k) block += lines[b + k] + "\n";
    const std::string where =
        path + " (pose at line " + std::to_string(line_numbers[b]) + ")";
    RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd m, ParseMatrix(block, where, 4, 4));
    RIR_ASSIGN_OR_RETURN(e.pose, PoseFromMatrix(Eigen::Matrix4d(m), where));
    entries.push_back(e);
  }
  return entries;
}

}  // namespace rir
