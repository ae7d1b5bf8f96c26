// seaic: exception types thrown at setup time (loading a model, building a controller,
// validating parameters). The control step never throws; it reports a status instead.
#pragma once

#include <stdexcept>
#include <string>

namespace seaic {

/// Base class of every exception seaic throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file that was asked for does not exist or cannot be read. Python: FileNotFoundError.
class FileNotFoundError : public Error {
 public:
  using Error::Error;
};

/// A robot description is malformed or describes something seaic cannot model
/// (unknown link, unsupported joint, non-physical inertia, ...). Python: ValueError.
class ModelError : public Error {
 public:
  using Error::Error;
};

/// A parameter is out of its valid range or has the wrong size. Python: ValueError.
/// `parameter()` is the name of the offending field (for example "K_t" or "tank_epsilon").
class InvalidParameter : public Error {
 public:
  InvalidParameter(std::string parameter, const std::string& what)
      : Error(parameter + ": " + what), parameter_(std::move(parameter)) {}
  const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

}  // namespace seaic
