#include "bsvr/mapping/mapper/MapJob.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

#include "bsvr/core/Assert.h"

namespace bsvr::mapping {

namespace {
// Publishes the worker's progress to the polling thread.
class SharedProgress final : public core::Progress {
 public:
  MapJobStatus snapshot() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    MapJobStatus s = m_status;
    s.elapsedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    if (s.done > m_firstDone && s.total > s.done)
      s.etaSeconds = (s.elapsedSeconds - m_firstDoneAt) / static_cast<double>(s.done - m_firstDone) *
                     static_cast<double>(s.total - s.done);
    else if (s.total > 0 && s.done >= s.total)
      s.etaSeconds = 0.0;
    return s;
  }
  void markFinished() {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_status.finished = true;
  }

 protected:
  void onUpdate(bool) override {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_status.stage != task()) {  // a new stage: its rate starts now (a resumed run skips frames)
      m_firstDone = done();
      m_firstDoneAt = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    }
    m_status.stage = task();
    m_status.done = done();
    m_status.total = total();
  }

 private:
  mutable std::mutex m_mutex;
  MapJobStatus m_status;
  std::size_t m_firstDone = 0;
  double m_firstDoneAt = 0.0;
  std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
};
}  // namespace

struct MapJob::Impl {
  SharedProgress progress;
  std::thread worker;
  std::optional<core::Result<MapReport>> result;
  bool waited = false;
};

MapJob::MapJob() : m_impl(std::make_unique<Impl>()) {}

std::unique_ptr<MapJob> MapJob::start(const std::filesystem::path& recording, const std::filesystem::path& outDir,
                                      const MapOptions& options) {
  std::unique_ptr<MapJob> job(new MapJob());
  Impl* impl = job->m_impl.get();
  impl->worker = std::thread([impl, recording, outDir, options]() {
    auto r = buildMap(recording, outDir, options, impl->progress);
    impl->result.emplace(std::move(r));
    impl->progress.markFinished();
  });
  return job;
}

MapJob::~MapJob() {
  if (m_impl && m_impl->worker.joinable()) {
    m_impl->progress.cancel();
    m_impl->worker.join();
  }
}

MapJobStatus MapJob::status() const { return m_impl->progress.snapshot(); }
void MapJob::cancel() { m_impl->progress.cancel(); }

core::Result<MapReport> MapJob::wait() {
  BSVR_ASSERT(!m_impl->waited, "mapping::MapJob::wait(): called twice");
  m_impl->waited = true;
  if (m_impl->worker.joinable()) m_impl->worker.join();
  return std::move(*m_impl->result);
}

}  // namespace bsvr::mapping
