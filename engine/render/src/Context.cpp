#include "bsvr/render/Context.h"

namespace bsvr::render {
namespace {
// Which bsvr context is current on this thread, so that makeCurrent() is a no-op when it already is.
thread_local Context* t_current = nullptr;
}  // namespace

Context::~Context() {
  if (t_current == this) t_current = nullptr;
}

void Context::makeCurrent() {
  if (t_current == this) return;
  makeCurrentImpl();
  t_current = this;
}

void Context::markCurrent() { t_current = this; }
void Context::forgetCurrent() { t_current = nullptr; }

}  // namespace bsvr::render
