// The exception hierarchy thrown at geotrace's API boundaries (file I/O, mesh building).
// Messages are one line and name the file, line or element at fault.
#pragma once

#include <stdexcept>
#include <string>

namespace geotrace {

// Base of every error geotrace reports to a caller.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The input is unreadable or malformed: missing file, bad syntax, NaN coordinates,
// indices out of range, degenerate faces, bad seeds or options.
class InputError : public Error {
 public:
  using Error::Error;
};

// The input is well formed but its connectivity is not a 2-manifold we can represent
// (non-manifold edges or vertices).
class TopologyError : public Error {
 public:
  using Error::Error;
};

}  // namespace geotrace
