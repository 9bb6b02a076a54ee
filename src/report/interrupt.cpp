#include "screwflow/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace screwflow {

namespace {
std::atomic<int> g_signal{0};
std::atomic<bool> g_polling{false};
// The pending temporary file: a fixed buffer, so the handler needs no allocation.
char g_pending[4096];
std::atomic<bool> g_has_pending{false};

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  if (g_polling.load()) return;
  if (g_has_pending.load()) ::unlink(g_pending);
  static const char msg[] = "screwflow: interrupted; no output written\n";
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
  ::_exit(128 + sig);
}
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void set_interrupt_polling(bool on) {
  g_polling.store(on);
}

int interrupt_signal() {
  return g_signal.load();
}

namespace detail {
void set_pending_temporary(const char* path) {
  if (!path || std::strlen(path) >= sizeof g_pending) {
    g_has_pending.store(false);
    return;
  }
  g_has_pending.store(false);
  std::strcpy(g_pending, path);
  g_has_pending.store(true);
}
}  // namespace detail

}  // namespace screwflow
