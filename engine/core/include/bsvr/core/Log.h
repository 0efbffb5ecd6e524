// engine/core: logging. The project logs through spdlog (spdlog::info, spdlog::warn, ...);
// this sets up the one stderr logger that the CLI and tests use.
#pragma once
#include <spdlog/spdlog.h>

#include <string_view>

namespace bsvr::core {
// level: "trace", "debug", "info", "warn", "error", "off". Unknown names fall back to "info".
void initLogging(std::string_view level = "info");
}  // namespace bsvr::core
