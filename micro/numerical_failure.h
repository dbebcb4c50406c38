// One exception type for a numerical method that failed: an increment too large
// to apply, a solve that does not converge. Unlike a bug it may be cured by a
// smaller step (a cutback) or must be reported to the user (exit code 2).
#pragma once

#include "micro/input_error.h"

#include <stdexcept>
#include <string>

namespace mhbs
{
  /// A failure of a numerical method, not of the input or of the code. The
  /// message is always one line (control bytes escaped, as InputError's).
  class NumericalFailure : public std::runtime_error
  {
  public:
    explicit NumericalFailure(const std::string &message)
      : std::runtime_error(escape_control_bytes(message))
    {}
  };
} // namespace mhbs
