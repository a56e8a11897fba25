// Status, StatusOr and the RIR_ macros.

#include "engine/runtime/status.h"

#include <gtest/gtest.h>

#include <memory>
#include <sstream>

namespace rir {
namespace {

TEST(StatusTest, OkAndStop) {
  EXPECT_TRUE(Status().ok());
  EXPECT_EQ(Status::Ok().ToString(), "OK");
  EXPECT_TRUE(Status::Stop().IsStop());
  EXPECT_FALSE(Status::Stop().ok());
  EXPECT_STREQ(StatusCodeName(StatusCode::kInvalidArgument),
               "invalid argument");
}

TEST(StatusTest, ContextGrowsOutwards) {
  Status s = InvalidArgumentError("bad value")
                 .WithContext("Process")
                 .WithContext("tick 12")
                 .WithContext("node sfm");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "bad value");
  EXPECT_EQ(s.context(),
            (std::vector<std::string>{"node sfm", "tick 12", "Process"}));
  EXPECT_EQ(s.ToString(), "node sfm: tick 12: Process: bad value");
  std::ostringstream os;
  os << s;
  EXPECT_EQ(os.str(), s.ToString());
  // Context on OK is a no-op: success needs no explanation.
  EXPECT_TRUE(Status::Ok().WithContext("x").context().empty());
  const Status original = NotFoundError("f");
  const Status copy = original.WithContext("c");
  EXPECT_TRUE(original.context().empty());
  EXPECT_EQ(copy.ToString(), "c: f");
}

TEST(StatusTest, ErrorConstructorsSetCodes) {
  EXPECT_EQ(NotFoundError("").code(), StatusCode::kNotFound);
  EXPECT_EQ(AlreadyExistsError("").code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(FailedPreconditionError("").code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(OutOfRangeError("").code(), StatusCode::kOutOfRange);
  EXPECT_EQ(DataLossError("").code(), StatusCode::kDataLoss);
  EXPECT_EQ(UnimplementedError("").code(), StatusCode::kUnimplemented);
  EXPECT_EQ(CancelledError("").code(), StatusCode::kCancelled);
  EXPECT_EQ(InternalError("").code(), StatusCode::kInternal);
}

StatusOr<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgumentError(std::to_string(x) + " is odd");
  return x / 2;
}

StatusOr<int> Quarter(int x) {
  RIR_ASSIGN_OR_RETURN(int half, Half(x));
  RIR_ASSIGN_OR_RETURN(int quarter, Half(half));
  return quarter;
}

Status CheckEven(int x) {
  RIR_RETURN_IF_ERROR(Half(x).status());
  return Status::Ok();
}

TEST(StatusOrTest, ValuesErrorsAndMacros) {
  EXPECT_EQ(Quarter(8).value(), 2);
  EXPECT_EQ(Quarter(6).status().message(), "3 is odd");
  EXPECT_TRUE(CheckEven(4).ok());
  EXPECT_EQ(CheckEven(5).message(), "5 is odd");
  StatusOr<std::unique_ptr<int>> moved = std::make_unique<int>(3);
  std::unique_ptr<int> p = std::move(moved).value();
  EXPECT_EQ(*p, 3);
  StatusOr<int> from_ok{Status::Ok()};
  EXPECT_EQ(from_ok.status().code(), StatusCode::kInternal);
}

TEST(StatusOrDeathTest, ValueOfErrorAborts) {
  EXPECT_DEATH(Half(3).value(), "value\\(\\) of a failed StatusOr: 3 is odd");
}

}  // namespace
}  // namespace rir
