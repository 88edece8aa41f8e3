/// \brief The project's exception type: a message that says what is wrong and what would fix it.
#pragma once

#include <stdexcept>
#include <string>

namespace lbm {

/// Thrown for input or set-up that cannot give a stable or accurate run. The message names the
/// quantity, the value and the accepted range or the fix; callers print it as it is.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace lbm
