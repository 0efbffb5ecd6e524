// engine/core: programmer-error checks. A failed BSVR_ASSERT names the function and aborts;
// user and data errors never use it (they return core::Result).
#pragma once
#include <source_location>
#include <string_view>

namespace bsvr::core {
[[noreturn]] void assertFailed(std::string_view condition, std::string_view message,
                               const std::source_location& where);
}  // namespace bsvr::core

#define BSVR_ASSERT(cond, msg)                                                                  \
  do {                                                                                          \
    if (!(cond)) ::bsvr::core::assertFailed(#cond, (msg), std::source_location::current());    \
  } while (false)
