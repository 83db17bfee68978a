// The two kinds of error mpstopo reports, in the lowest layer that throws, so that every layer
// above can throw and catch them without including what it does not use. `mpstopo` exits with 2
// for the first and 3 for the second.
#pragma once

#include <stdexcept>

namespace mpstopo {

// An error in the input: the message names the file, the key, the value and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The machine, not the input, stopped the run: a file could not be written (full device, no
// permission), memory ran out, or the run was interrupted.
class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mpstopo
