#pragma once
// xgrasp's one error type. Every failure that a user can cause (bad file, bad value) is thrown as
// xg::Error with a message that names the function and the bad value, OpenCV style:
//   "Atlas::load: resolution 2.0 mm/px does not match scene 1.5 mm/px".
#include <sstream>
#include <stdexcept>
#include <string>

namespace xg {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Builds a message from streamable parts and throws xg::Error.
template <typename... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  throw Error(out.str());
}

}  // namespace xg
