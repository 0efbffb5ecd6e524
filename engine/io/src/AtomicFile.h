// engine/io (private): writing output files so that a failure never leaves a partial file behind.
// Data goes to a hidden temporary beside the target (same filesystem, so the final rename is atomic)
// and is renamed only after everything was written and flushed.
#pragma once
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::io::detail {

class AtomicFile {
 public:
  // `function` names the public API for error messages, e.g. "io::writePly()".
  AtomicFile(std::filesystem::path target, std::string_view function);
  ~AtomicFile();  // removes the temporary unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  core::Status open();
  std::FILE* file() { return m_file; }
  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Closes, checks for write errors, renames onto the target.
  core::Status commit();
  const std::filesystem::path& tempPath() const { return m_temp; }

 private:
  std::filesystem::path m_target;
  std::filesystem::path m_temp;
  std::string m_function;
  std::FILE* m_file = nullptr;
  bool m_failed = false;
  bool m_committed = false;
};

// Writes a whole file through AtomicFile.
core::Status writeFileAtomic(const std::filesystem::path& target, const void* data, std::size_t size,
                             std::string_view function);

// Several outputs written to temporaries first, renamed together at the end (a .gltf with its .bin
// and textures); on failure every temporary is removed and no target is touched.
class AtomicFileSet {
 public:
  explicit AtomicFileSet(std::string_view function) : m_function(function) {}
  ~AtomicFileSet();
  core::Status add(const std::filesystem::path& target, const void* data, std::size_t size);
  core::Status commit();

 private:
  std::string m_function;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> m_files;  // temp, target
  bool m_committed = false;
};

std::filesystem::path tempPathFor(const std::filesystem::path& target);

}  // namespace bsvr::io::detail
