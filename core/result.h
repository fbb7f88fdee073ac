#pragma once
// Result<T>: a value or an Error, returned across boundaries (parsing, CLI, I/O, solvers).
#include <string>
#include <utility>
#include <variant>

namespace qocsim::core {

enum class ErrorCode {
  kBadInput = 2,  // the user's input is wrong: the CLI exits 2
  kRuntime = 1,   // the input was fine but the work failed: exit 1
};

struct Error {
  ErrorCode code = ErrorCode::kBadInput;
  std::string message;  // names the field and the problem
  std::string where;    // file:line, option name, or empty

  std::string What() const { return where.empty() ? message : where + ": " + message; }
};

inline Error BadInput(std::string message, std::string where = {}) {
  return Error{ErrorCode::kBadInput, std::move(message), std::move(where)};
}
inline Error RuntimeFailure(std::string message, std::string where = {}) {
  return Error{ErrorCode::kRuntime, std::move(message), std::move(where)};
}

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<0>(v_); }
  T& value() & { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Result<void>: success or an Error.
struct Ok {};
using Status = Result<Ok>;

}  // namespace qocsim::core

// Propagates an error out of a function returning Result<...>.
#define QOCSIM_TRY(expr)                               \
  do {                                                 \
    auto qocsim_try_ = (expr);                         \
    if (!qocsim_try_.ok()) return qocsim_try_.error(); \
  } while (0)
