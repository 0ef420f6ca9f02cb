#pragma once
// The documented exception types of Digitus. Configuration, files, models and identification
// throw these with a message a user can act on (which file, line, field; what is allowed).
// The per-cycle path never throws: it returns a [[nodiscard]] status instead.
#include <stdexcept>
#include <string>

namespace digitus {

/// Base of every Digitus exception; `what()` is the whole message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration value (YAML, command line, parameter struct) is missing or out of range.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A file cannot be opened, read, parsed or written.
class FileError : public Error {
 public:
  using Error::Error;
};

/// A model (polynomials, sample time, structure) is invalid for the use asked of it.
class ModelError : public Error {
 public:
  using Error::Error;
};

/// Measured or logged data (CSV rows, signals) is malformed or unusable.
class DataError : public Error {
 public:
  using Error::Error;
};

/// A failure at run time, not caused by bad input: a result that is not finite, a middleware
/// or device failure. The tools exit 1 on it (every other Error is bad input: exit 2;
/// digitus/common/exit_code.hpp).
class RunTimeError : public Error {
 public:
  using Error::Error;
};

}  // namespace digitus
