// mapping/mapper: the mapper as a background module. MapJob runs buildMap() on its own worker
// thread; the caller (the CLI's progress bar, later the editor's frame loop) polls status() —
// stage, frames done / total, elapsed time and an ETA — without blocking, may cancel() at any time
// (the worker stops at the next frame and leaves its checkpoint, so a later job with
// MapOptions::resume continues), and collects the report with wait(). Destroying a running job
// cancels and joins it.
#pragma once
#include <memory>
#include <string>

#include "bsvr/mapping/mapper/MapBuilder.h"

namespace bsvr::mapping {

struct MapJobStatus {
  std::string stage;
  std::size_t done = 0, total = 0;
  double elapsedSeconds = 0.0;
  double etaSeconds = -1.0;  // < 0 while unknown
  bool finished = false;     // wait() returns at once
};

class MapJob {
 public:
  static std::unique_ptr<MapJob> start(const std::filesystem::path& recording, const std::filesystem::path& outDir,
                                       const MapOptions& options);
  ~MapJob();
  MapJob(const MapJob&) = delete;
  MapJob& operator=(const MapJob&) = delete;

  MapJobStatus status() const;
  void cancel();
  // Joins the worker (blocks until it has finished) and returns its result; call once.
  core::Result<MapReport> wait();

 private:
  MapJob();
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace bsvr::mapping
