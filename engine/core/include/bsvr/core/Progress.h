// engine/core: progress reporting and cancellation for every long task.
// A task calls begin(), then step()/set() as it goes, and polls cancelled() at safe points; when
// cancelled it stops without writing partial output (it writes to a temporary and renames at the end).
#pragma once
#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

namespace bsvr::core {

class Progress {
 public:
  virtual ~Progress() = default;
  void begin(std::string_view task, std::size_t total);
  void set(std::size_t done);
  void step(std::size_t n = 1) { set(m_done + n); }
  void end();
  bool cancelled() const { return m_cancel.load(std::memory_order_relaxed); }
  void cancel() { m_cancel.store(true, std::memory_order_relaxed); }
  std::size_t done() const { return m_done; }
  std::size_t total() const { return m_total; }
  const std::string& task() const { return m_task; }

 protected:
  virtual void onUpdate(bool finished) { (void)finished; }

 private:
  std::string m_task;
  std::size_t m_total = 0;
  std::size_t m_done = 0;
  std::atomic<bool> m_cancel{false};
};

// Reports nothing; still cancellable. For tests and library callers that do not care.
class SilentProgress final : public Progress {};

// A one-line bar on stderr ("\r"-updated on a terminal, a line every 10 % otherwise).
class ConsoleProgress final : public Progress {
 public:
  ConsoleProgress();

 protected:
  void onUpdate(bool finished) override;

 private:
  bool m_tty;
  int m_lastPercent = -1;
  std::chrono::steady_clock::time_point m_lastPrint{};
  std::chrono::steady_clock::time_point m_start{};
};

// Routes SIGINT/SIGTERM to progress.cancel() for the lifetime of this object (CLI use).
class CancelOnSignal {
 public:
  explicit CancelOnSignal(Progress& progress);
  ~CancelOnSignal();
  CancelOnSignal(const CancelOnSignal&) = delete;
  CancelOnSignal& operator=(const CancelOnSignal&) = delete;
};

}  // namespace bsvr::core
