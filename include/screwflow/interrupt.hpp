#pragma once
// SIGINT / SIGTERM. By default an interrupted command exits at once with status 128 + signal, after
// removing the temporary file it may be writing (write_file_atomic), so nothing half-written is
// left. A long computation that can stop cleanly (the DEM writes a checkpoint) switches to polling:
// the handler then only records the signal and the computation asks interrupt_signal() at safe
// points.

namespace screwflow {

// Installs the handlers for SIGINT and SIGTERM (idempotent).
void install_interrupt_handlers();

// true: record the signal and return (poll interrupt_signal()); false (default): clean up and exit.
void set_interrupt_polling(bool on);

// The signal received (SIGINT or SIGTERM) or 0.
int interrupt_signal();

namespace detail {
// Used by write_file_atomic: the temporary file the handler must remove (nullptr for none).
void set_pending_temporary(const char* path);
}  // namespace detail

}  // namespace screwflow
