// Cooperative interruption: SIGINT/SIGTERM/SIGHUP only set a flag (the handler
// does nothing else, so it is async-signal-safe); long loops poll it at points
// where stopping leaves a consistent state and throw Interrupted, so that the
// program can clean up or keep a resumable checkpoint (SPEC §8).
#pragma once

#include <stdexcept>
#include <string>

namespace mhbs
{
  /// Thrown at a poll point after a termination signal arrived.
  class Interrupted : public std::runtime_error
  {
  public:
    explicit Interrupted(int signal);
    int signal() const { return signal_; }

  private:
    int signal_;
  };

  /// Installs the flag-setting handler for SIGINT, SIGTERM and SIGHUP. A second
  /// signal of the same kind terminates at once (the default action).
  void install_interrupt_handlers();
  /// The signal that arrived, or 0.
  int interrupt_signal();
  /// Throws Interrupted if a signal arrived. Cheap: one load of a flag.
  inline void throw_if_interrupted()
  {
    if (const int s = interrupt_signal())
      throw Interrupted(s);
  }
  /// For tests: as if `signal` had arrived (0 clears).
  void request_interrupt(int signal);
} // namespace mhbs
