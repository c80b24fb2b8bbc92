#pragma once
// Layered errors of the core: a UserError is the user's to fix (bad input file, bad
// option value) and maps to exit code 1; an InternalError is a bug or a broken
// invariant of ours. Devices do not throw: they return status values (devices/).
#include <cstddef>
#include <stdexcept>
#include <string>

namespace coverit {

/// Base of every exception the core throws on purpose.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Bad input: names the file (or field) and, where known, the line or byte offset.
class UserError : public Error {
public:
  explicit UserError(const std::string& message) : Error(message) {}
  /// "FILE:LINE: MESSAGE" (line 0 = no line), the form compilers use.
  UserError(const std::string& file, std::size_t line, const std::string& message)
      : Error(format(file, line, message)), file_(file), line_(line) {}

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }

private:
  static std::string format(const std::string& file, std::size_t line, const std::string& message);
  std::string file_;
  std::size_t line_ = 0;
};

/// A broken invariant inside Cover-it: never the user's fault.
class InternalError : public Error {
public:
  using Error::Error;
};

/// A long stage was stopped through its progress callback.
class Cancelled : public Error {
public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace coverit
