#include "server/logging.h"

#include <spdlog/async.h>
#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <vector>

namespace hapfem::server {

void SetUpLogging(const LoggingSettings& settings) {
  // One logging thread for the daemon's life; a reopened file gets a new logger on it.
  if (!spdlog::thread_pool()) spdlog::init_thread_pool(settings.queue_lines, 1);
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!settings.file.empty()) {
    sinks.push_back(std::make_shared<spdlog::sinks::rotating_file_sink_mt>(
        settings.file.string(), settings.max_file_bytes, settings.max_files));
  }
  auto logger = std::make_shared<spdlog::async_logger>(
      "hapfemd", sinks.begin(), sinks.end(), spdlog::thread_pool(),
      spdlog::async_overflow_policy::overrun_oldest);
  logger->set_level(spdlog::level::from_str(settings.level));
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
  spdlog::flush_every(std::chrono::seconds(1));  // a thread of spdlog's own
}

void ReopenLogFile(const LoggingSettings& settings) {
  if (settings.file.empty()) return;
  spdlog::default_logger()->flush();
  SetUpLogging(settings);
  spdlog::info("log file reopened");
  spdlog::default_logger()->flush();
}

uint64_t LogLinesDropped() {
  const std::shared_ptr<spdlog::details::thread_pool> pool = spdlog::thread_pool();
  return pool ? pool->overrun_counter() : 0;
}

void StopLogging() { spdlog::shutdown(); }

}  // namespace hapfem::server
