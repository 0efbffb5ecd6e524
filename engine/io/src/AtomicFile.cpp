#include "AtomicFile.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

namespace bsvr::io::detail {

std::filesystem::path tempPathFor(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + ".tmp" + std::to_string(::getpid()) +
                           "_" + std::to_string(counter.fetch_add(1));
  return target.parent_path() / name;
}

AtomicFile::AtomicFile(std::filesystem::path target, std::string_view function)
    : m_target(std::move(target)), m_temp(tempPathFor(m_target)), m_function(function) {}

AtomicFile::~AtomicFile() {
  if (m_file) std::fclose(m_file);
  if (!m_committed) {
    std::error_code ec;
    std::filesystem::remove(m_temp, ec);
  }
}

core::Status AtomicFile::open() {
  m_file = std::fopen(m_temp.c_str(), "wb");
  if (!m_file)
    return core::fail("{}: {}: cannot create file: {}", m_function, m_target.string(),
                      std::strerror(errno));
  return {};
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (!m_file || m_failed || size == 0) return;
  if (std::fwrite(data, 1, size, m_file) != size) m_failed = true;
}

core::Status AtomicFile::commit() {
  BSVR_ASSERT(m_file, "AtomicFile::commit() without a successful open()");
  const bool flushOk = std::fflush(m_file) == 0;
  const int closeRc = std::fclose(m_file);
  m_file = nullptr;
  if (m_failed || !flushOk || closeRc != 0)
    return core::fail("{}: {}: write failed: {}", m_function, m_target.string(), std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(m_temp, m_target, ec);
  if (ec)
    return core::fail("{}: {}: cannot rename temporary into place: {}", m_function, m_target.string(),
                      ec.message());
  m_committed = true;
  return {};
}

core::Status writeFileAtomic(const std::filesystem::path& target, const void* data, std::size_t size,
                             std::string_view function) {
  AtomicFile file(target, function);
  if (auto s = file.open(); !s) return s;
  file.write(data, size);
  return file.commit();
}

AtomicFileSet::~AtomicFileSet() {
  if (m_committed) return;
  std::error_code ec;
  for (const auto& [temp, target] : m_files) std::filesystem::remove(temp, ec);
}

core::Status AtomicFileSet::add(const std::filesystem::path& target, const void* data, std::size_t size) {
  const auto temp = tempPathFor(target);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f)
    return core::fail("{}: {}: cannot create file: {}", m_function, target.string(), std::strerror(errno));
  m_files.emplace_back(temp, target);
  const bool ok = (size == 0 || std::fwrite(data, 1, size, f) == size) && std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed)
    return core::fail("{}: {}: write failed: {}", m_function, target.string(), std::strerror(errno));
  return {};
}

core::Status AtomicFileSet::commit() {
  for (const auto& [temp, target] : m_files) {
    std::error_code ec;
    std::filesystem::rename(temp, target, ec);
    if (ec)
      return core::fail("{}: {}: cannot rename temporary into place: {}", m_function, target.string(),
                        ec.message());
  }
  m_committed = true;
  return {};
}

}  // namespace bsvr::io::detail
