// engine/io (private): whole-file reading with error messages that name the caller and the file.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::io::detail {

core::Result<std::vector<std::uint8_t>> readFileBytes(const std::filesystem::path& path,
                                                      std::string_view function);
core::Result<std::string> readFileText(const std::filesystem::path& path, std::string_view function);
std::string lowerExtension(const std::filesystem::path& path);

}  // namespace bsvr::io::detail
