#pragma once
// The reliability tests' daemon sessions: dropped after 1 s of silence (the default 10 s would
// make the timeouts they wait for slow), pinged every 200 ms.

namespace hapfem::reliability {

inline constexpr char kShortSessions[] =
    "[sessions]\nping_interval_ms = 200\nwarn_after_ms = 500\ndrop_after_ms = 1000\n";

}  // namespace hapfem::reliability
