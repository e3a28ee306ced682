#include "mmca/hardware/stats_json.hpp"

#include <sstream>

namespace mmca::hardware {

nlohmann::json server_stats_json(const ServerStats& st, const std::string& endpoint,
                                 const std::string& driver) {
  return {{"command", "hw-server"},
          {"endpoint", endpoint},
          {"driver", driver},
          {"received", st.received.load()},
          {"cycles", st.cycles.load()},
          {"dropped",
           {{"malformed", st.malformed.load()},
            {"oversized", st.oversized.load()},
            {"out_of_order", st.out_of_order.load()},
            {"replayed", st.replayed.load()},
            {"no_session", st.no_session.load()}}},
          {"refused", st.refused.load()},
          {"auth_denied", st.auth_denied.load()},
          {"sessions", st.sessions.load()},
          {"holds", st.holds.load()},
          {"watchdog_holds", st.watchdog_holds.load()}};
}

std::string server_stats_summary(const ServerStats& st) {
  std::ostringstream s;
  s << st.sessions << " session(s), " << st.cycles << " cycles, " << st.dropped()
    << " messages dropped, " << st.auth_denied << " clients refused by CURVE, " << st.holds
    << " hold(s)";
  return s.str();
}

}  // namespace mmca::hardware
