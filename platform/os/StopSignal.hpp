#pragma once
// Clean stop on SIGINT/SIGTERM for the onboard run loop. install_stop_handlers() installs, with
// sigaction (no SA_RESTART, so a blocking read returns EINTR), a handler that only stores the signal
// number in a lock-free atomic; the run loop polls stop_requested() between ticks, then drains and
// flushes every log and returns. A second signal while stopping is ignored by the handler (the
// loop is already on its way out); the default action is restored by restore_default_handlers().
// Async-signal-safe: the handler does nothing but the atomic store.
namespace slipnav {

// Returns false (errno set) when sigaction refused. Idempotent.
bool install_stop_handlers();
void restore_default_handlers();
bool stop_requested();
int stop_signal();           // the signal that asked to stop (SIGINT, SIGTERM), or 0
void request_stop(int sig);  // as if `sig` had been received (programmatic stop, tests)
void clear_stop_request();   // tests: forget a previous stop

}  // namespace slipnav
