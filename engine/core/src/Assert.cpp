#include "bsvr/core/Assert.h"

#include <cstdio>
#include <cstdlib>

namespace bsvr::core {
void assertFailed(std::string_view condition, std::string_view message, const std::source_location& where) {
  std::fprintf(stderr, "bsvr: assertion failed in %s (%s:%u): %.*s [%.*s]\n", where.function_name(),
               where.file_name(), static_cast<unsigned>(where.line()), static_cast<int>(message.size()),
               message.data(), static_cast<int>(condition.size()), condition.data());
  std::fflush(stderr);
  std::abort();
}
}  // namespace bsvr::core
