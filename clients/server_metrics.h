#pragma once
// hapfemd's HTTP side (docs/OPERATIONS.md): GET a page, read a value of /metrics (the
// Prometheus text format). For tools and tests; blocking, bounded by a timeout.

#include <cstdint>
#include <string>

namespace hapfem::client {

/// GET path from host:port over HTTP/1.0; the status line, headers and body, or "" if the
/// server could not be reached or did not answer within timeout_ms.
std::string HttpGet(const std::string& host, uint16_t port, const std::string& path,
                    int timeout_ms = 5000);

/// The value of "name{labels} value" or "name value" in a /metrics text; NaN if absent.
double MetricValue(const std::string& metrics, const std::string& name_and_labels);
/// `name{probe="<slot>"}`: the series of the session holding that probe, as hapfemd labels them.
std::string ProbeMetric(const std::string& name, int probe_slot);

}  // namespace hapfem::client
