#include "FileBytes.h"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace bsvr::io::detail {
namespace {

template <class Container>
core::Result<Container> readAll(const std::filesystem::path& path, std::string_view function) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return core::fail("{}: {}: file not found", function, path.string());
  if (std::filesystem::is_directory(path, ec))
    return core::fail("{}: {}: is a directory, not a file", function, path.string());
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return core::fail("{}: {}: cannot open: {}", function, path.string(), std::strerror(errno));
  Container out;
  if (std::fseek(f.get(), 0, SEEK_END) == 0) {
    const long size = std::ftell(f.get());
    if (size > 0) out.reserve(static_cast<std::size_t>(size));
    std::fseek(f.get(), 0, SEEK_SET);
  }
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, f.get());
    out.insert(out.end(), buffer, buffer + n);
    if (n < sizeof buffer) break;
  }
  if (std::ferror(f.get())) return core::fail("{}: {}: read error", function, path.string());
  return out;
}

}  // namespace

core::Result<std::vector<std::uint8_t>> readFileBytes(const std::filesystem::path& path,
                                                      std::string_view function) {
  return readAll<std::vector<std::uint8_t>>(path, function);
}

core::Result<std::string> readFileText(const std::filesystem::path& path, std::string_view function) {
  return readAll<std::string>(path, function);
}

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace bsvr::io::detail
