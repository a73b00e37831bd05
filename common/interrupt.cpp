#include "common/interrupt.h"

#include <csignal>
#include <cstring>
#include <string>

namespace kart {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void onInterrupt(int signal) {
  g_signal = signal;
  std::signal(signal, SIG_DFL);  // a second one ends the process at once
}

}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") + strsignal(signal)), signal_(signal) {}

void installInterruptHandlers() {
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

int interruptSignal() { return g_signal; }

void throwIfInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

}  // namespace kart
