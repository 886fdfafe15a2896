#include "railvib/core/error.hpp"

#include <string_view>

namespace railvib::internal {

namespace {
// __FILE__ is the build machine's absolute path; a user's message names the file only.
std::string_view Basename(std::string_view path) {
  const auto slash = path.find_last_of("/\\");
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}
}  // namespace

void ThrowDemandFailure(const char* condition, const char* file, int line,
                        const std::string& message) {
  // Built piecewise: chained operator+ on std::string trips GCC 12's -Wrestrict false positive.
  std::string what = "internal error (please report): ";
  what.append(message).append(" [").append(condition).append("] at ");
  what.append(Basename(file)).append(":").append(std::to_string(line));
  throw InternalError(what);
}

}  // namespace railvib::internal
