#include "bsvr/core/Log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <string>

namespace bsvr::core {
void initLogging(std::string_view level) {
  auto logger = spdlog::get("bsvr");
  if (!logger) logger = spdlog::stderr_color_mt("bsvr");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%^[%l]%$ %v");
  const spdlog::level::level_enum lvl = spdlog::level::from_str(std::string(level));
  spdlog::set_level(lvl == spdlog::level::off && level != "off" ? spdlog::level::info : lvl);
}
}  // namespace bsvr::core
