#pragma once
// Status and StatusOr: how every engine and node call reports success or
// failure. A Status carries a code, a message and a context chain that grows
// as the error travels up ("node sfm: tick 12: Process: <message>").
//
// kStop is not an error: a source returns it to end its stream.

#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace rir {

enum class StatusCode {
  kOk = 0,
  kStop,                // a source's stream has ended (not an error)
  kInvalidArgument,     // bad parameter, bad input value
  kNotFound,            // file, key, node type, port not found
  kAlreadyExists,       // duplicate registration, duplicate name
  kFailedPrecondition,  // called in the wrong state, missing input
  kOutOfRange,          // index or value outside the allowed range
  kDataLoss,            // truncated or corrupt file
  kUnimplemented,       // feature not available in this build
  kCancelled,           // the run was stopped because of another failure
  kInternal,            // a bug, or an exception thrown by a node
};

// Human name of a code ("invalid argument").
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK
  Status(StatusCode code, std::string message)
      : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status Stop() { return Status(StatusCode::kStop, "end of stream"); }

  bool ok() const { return code_ == StatusCode::kOk; }
  bool IsStop() const { return code_ == StatusCode::kStop; }
  StatusCode code() const { return code_; }
  // The innermost message, without context.
  const std::string& message() const { return message_; }
  // Context entries, outermost first.
  const std::vector<std::string>& context() const { return context_; }

  // Returns a copy with `what` prepended to the context chain. No-op on OK.
  Status WithContext(std::string what) const&;
  Status WithContext(std::string what) &&;

  // "context1: context2: message" (or "OK").
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::vector<std::string> context_;
};

std::ostream& operator<<(std::ostream& os, const Status& status);

Status InvalidArgumentError(std::string message);
Status NotFoundError(std::string message);
Status AlreadyExistsError(std::string message);
Status FailedPreconditionError(std::string message);
Status OutOfRangeError(std::string message);
Status DataLossError(std::string message);
Status UnimplementedError(std::string message);
Status CancelledError(std::string message);
Status InternalError(std::string message);

// A value or a non-OK status. Accessing value() of an error aborts with the
// status printed, so check ok() first (or use RIR_ASSIGN_OR_RETURN).
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(const T& value) : value_(value) {}        // NOLINT
  StatusOr(T&& value) : value_(std::move(value)) {}  // NOLINT
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT
    if (status_.ok()) {
      status_ = InternalError("StatusOr constructed from an OK status");
    }
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  const T& value() const& {
    CheckOk();
    return *value_;
  }
  T& value() & {
    CheckOk();
    return *value_;
  }
  T&& value() && {
    CheckOk();
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  void CheckOk() const;
  Status status_;
  std::optional<T> value_;
};

[[noreturn]] void AbortOnBadStatusAccess(const Status& status);

template <typename T>
void StatusOr<T>::CheckOk() const {
  if (!status_.ok()) AbortOnBadStatusAccess(status_);
}

}  // namespace rir

#define RIR_STATUS_CONCAT_INNER(a, b) a##b
#define RIR_STATUS_CONCAT(a, b) RIR_STATUS_CONCAT_INNER(a, b)

// Returns from the enclosing function if `expr` (a Status) is not OK.
#define RIR_RETURN_IF_ERROR(expr)                               \
  do {                                                          \
    ::rir::Status rir_status_tmp_ = (expr);                     \
    if (!rir_status_tmp_.ok()) return rir_status_tmp_;          \
  } while (0)

// `lhs = value of expr` (a StatusOr), or returns its status.
#define RIR_ASSIGN_OR_RETURN(lhs, expr)                                    \
  auto RIR_STATUS_CONCAT(rir_statusor_, __LINE__) = (expr);                \
  if (!RIR_STATUS_CONCAT(rir_statusor_, __LINE__).ok())                    \
    return RIR_STATUS_CONCAT(rir_statusor_, __LINE__).status();            \
  lhs = std::move(RIR_STATUS_CONCAT(rir_statusor_, __LINE__)).value()
