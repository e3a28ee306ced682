// The hardware server's counters as `mmca hw-server` reports them when it stops: the JSON of
// --format json (docs/hardware.md) and the one-line text summary.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "mmca/hardware/server.hpp"

namespace mmca::hardware {

nlohmann::json server_stats_json(const ServerStats& st, const std::string& endpoint,
                                 const std::string& driver);
/// "N session(s), N cycles, N messages dropped, N clients refused by CURVE, N hold(s)".
std::string server_stats_summary(const ServerStats& st);

}  // namespace mmca::hardware
