#include "micro/interrupt.h"

#include <csignal>
#include <cstring>

namespace mhbs
{
  namespace
  {
    volatile std::sig_atomic_t received = 0;

    extern "C" void on_signal(int s)
    {
      received = s;
      std::signal(s, SIG_DFL); // a second Ctrl-C ends the process at once
    }
  } // namespace

  Interrupted::Interrupted(int s)
    : std::runtime_error(std::string("interrupted by signal ") + std::to_string(s) + " (" + strsignal(s) + ")")
    , signal_(s)
  {}

  void install_interrupt_handlers()
  {
    for (int s : {SIGINT, SIGTERM, SIGHUP})
      std::signal(s, on_signal);
  }

  int  interrupt_signal() { return received; }
  void request_interrupt(int s) { received = s; }
} // namespace mhbs
