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

// What an error's `where` names. Code that renames a location (a field key under its section,
// a key as the flag or keyword argument that set it) acts on kField only and reads this kind,
// never the characters of `where` (a file "h.csv" is not a key).
enum class WhereKind {
  kUnspecified,  // not yet typed at its source: a field key unless it looks like a file or flag
  kFile,         // a path, or path:line
  kFlag,         // a command-line option ("--out", "--set network.q_ul")
  kField,        // a config field key ("sigma", "network.q_ul")
};

struct Error {
  ErrorCode code = ErrorCode::kBadInput;
  std::string message;  // names the field and the problem
  std::string where;    // file:line, option name, field key, or empty
  WhereKind kind = WhereKind::kUnspecified;

  std::string What() const { return where.empty() ? message : where + ": " + message; }
  // True when `where` is a field key (typed so, or untyped and neither a path nor a flag).
  bool AtField() const {
    if (where.empty() || kind == WhereKind::kFile || kind == WhereKind::kFlag) return false;
    return kind == WhereKind::kField ||
           (where.rfind("--", 0) != 0 && where.find_first_of("/: ") == std::string::npos);
  }
};

inline Error BadInput(std::string message, std::string where = {}) {
  return Error{ErrorCode::kBadInput, std::move(message), std::move(where)};
}
inline Error RuntimeFailure(std::string message, std::string where = {}) {
  return Error{ErrorCode::kRuntime, std::move(message), std::move(where)};
}
// The same, with the location's kind given where it is known.
inline Error BadInput(std::string message, std::string where, WhereKind kind) {
  return Error{ErrorCode::kBadInput, std::move(message), std::move(where), kind};
}
inline Error RuntimeFailure(std::string message, std::string where, WhereKind kind) {
  return Error{ErrorCode::kRuntime, std::move(message), std::move(where), kind};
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
