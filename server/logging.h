#pragma once
// The daemon's logger (spdlog): console (stderr) and, when configured, a rotating file.
// Only the main and network threads log; the simulation thread never does. Asynchronous: a
// line is queued and written by a logging thread of its own, so that no thread that logs ever
// waits on stderr or the disk (a pipe nobody reads, a slow file system). When the queue is
// full (logging.queue_lines) the oldest line is dropped and counted. SIGHUP reopens the file
// (after logrotate moved it).

#include <cstdint>

#include "server/daemon_config.h"

namespace hapfem::server {

/// Sets up the default logger. @throws spdlog::spdlog_ex if the file cannot be opened.
void SetUpLogging(const LoggingSettings& settings);
/// Opens the log file again (SIGHUP). Main or network thread.
void ReopenLogFile(const LoggingSettings& settings);
/// Lines dropped so far because the queue was full (its writer was blocked or slow).
uint64_t LogLinesDropped();
/// Writes every line still queued and stops the logging thread. At exit.
void StopLogging();

}  // namespace hapfem::server
