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
  kNone,   // no location
  kFile,   // a path, or path:line
  kFlag,   // a command-line option ("--out", "--set network.q_ul")
  kField,  // a config field key ("sigma", "network.q_ul")
  kStage,  // a step of the work or a tool it runs ("merge", "sbatch", "render")
};

// A typed location: build one with AtFile, AtFlag, AtKey or AtStage.
struct Where {
  std::string text;
  WhereKind kind = WhereKind::kNone;
};
inline Where AtFile(std::string path_or_line) {
  return {std::move(path_or_line), WhereKind::kFile};
}
inline Where AtFlag(std::string flag) { return {std::move(flag), WhereKind::kFlag}; }
inline Where AtKey(std::string key) { return {std::move(key), WhereKind::kField}; }
inline Where AtStage(std::string stage) { return {std::move(stage), WhereKind::kStage}; }

struct Error {
  ErrorCode code = ErrorCode::kBadInput;
  std::string message;  // names the field and the problem
  std::string where;    // file:line, option name, field key, or empty
  WhereKind kind = WhereKind::kNone;
  int os_error = 0;  // errno of the system call that failed on `where`, 0: none

  std::string What() const { return where.empty() ? message : where + ": " + message; }
  bool AtField() const { return kind == WhereKind::kField && !where.empty(); }
  // Moves the error to another location of the given kind (the message is kept).
  Error& MoveTo(Where to) {
    where = std::move(to.text);
    kind = where.empty() ? WhereKind::kNone : to.kind;
    return *this;
  }
};

inline Error BadInput(std::string message, Where where = {}) {
  Error e{ErrorCode::kBadInput, std::move(message)};
  e.MoveTo(std::move(where));
  return e;
}
inline Error RuntimeFailure(std::string message, Where where = {}) {
  Error e{ErrorCode::kRuntime, std::move(message)};
  e.MoveTo(std::move(where));
  return e;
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

// A result's success or error, without its value.
template <typename T>
Status StatusOf(const Result<T>& r) {
  if (r.ok()) return Ok{};
  return r.error();
}

}  // namespace qocsim::core

// Propagates an error out of a function returning Result<...>.
#define QOCSIM_TRY(expr)                               \
  do {                                                 \
    auto qocsim_try_ = (expr);                         \
    if (!qocsim_try_.ok()) return qocsim_try_.error(); \
  } while (0)
