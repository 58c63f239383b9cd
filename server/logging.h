#pragma once
// The daemon's logger (spdlog): console (stderr) and, when configured, a rotating file.
// Only the main and network threads log; the simulation thread never does. SIGHUP reopens the
// file (after logrotate moved it).

#include "server/daemon_config.h"

namespace hapfem::server {

/// Sets up the default logger. @throws spdlog::spdlog_ex if the file cannot be opened.
void SetUpLogging(const LoggingSettings& settings);
/// Opens the log file again (SIGHUP). Main or network thread.
void ReopenLogFile(const LoggingSettings& settings);

}  // namespace hapfem::server
