#include "bsvr/core/Progress.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "bsvr/core/Assert.h"

namespace bsvr::core {

void Progress::begin(std::string_view task, std::size_t total) {
  m_task = task;
  m_total = total;
  m_done = 0;
  onUpdate(false);
}

void Progress::set(std::size_t done) {
  m_done = done;
  onUpdate(false);
}

void Progress::end() {
  m_done = m_total;
  onUpdate(true);
}

ConsoleProgress::ConsoleProgress() : m_tty(isatty(STDERR_FILENO) != 0) {}

void ConsoleProgress::onUpdate(bool finished) {
  using clock = std::chrono::steady_clock;
  const auto now = clock::now();
  if (done() == 0 && !finished) m_start = now;
  const int percent = total() > 0 ? static_cast<int>(100.0 * static_cast<double>(done()) / static_cast<double>(total())) : 0;
  if (m_tty) {
    if (!finished && percent == m_lastPercent && now - m_lastPrint < std::chrono::milliseconds(200)) return;
    const int width = 30;
    const int filled = percent * width / 100;
    std::fprintf(stderr, "\r%-28.28s [%.*s%*s] %3d%% (%zu/%zu)", task().c_str(), filled,
                 "##############################", width - filled, "", percent, done(), total());
    if (finished) {
      const double s = std::chrono::duration<double>(now - m_start).count();
      std::fprintf(stderr, " %.1f s\n", s);
    }
  } else {
    if (!finished && percent / 10 == m_lastPercent / 10) return;
    if (finished)
      std::fprintf(stderr, "%s: done (%zu)\n", task().c_str(), total());
    else
      std::fprintf(stderr, "%s: %d%% (%zu/%zu)\n", task().c_str(), percent, done(), total());
  }
  std::fflush(stderr);
  m_lastPercent = percent;
  m_lastPrint = now;
}

namespace {
std::atomic<Progress*> g_signalTarget{nullptr};
void onSignal(int) {
  if (Progress* p = g_signalTarget.load()) p->cancel();
}
}  // namespace

CancelOnSignal::CancelOnSignal(Progress& progress) {
  BSVR_ASSERT(g_signalTarget.load() == nullptr, "CancelOnSignal(): only one may be active");
  g_signalTarget.store(&progress);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

CancelOnSignal::~CancelOnSignal() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  g_signalTarget.store(nullptr);
}

}  // namespace bsvr::core
