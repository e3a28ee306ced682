// mmca sweep under mpirun: how the ranks of one sweep fail together (RankGuard) and what each
// rank's share cost (ShareTimes, --rank-times). Private to cmd_sweep.cpp.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/simulation/mpi.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {

// Under mpirun (more than one rank) every rank reaches the run's one gather exactly once — with
// its share, or with the exit status it stopped with and its messages — because a rank that left
// early would leave the others waiting in the gather forever (mpi::gather_shares). Until then a
// rank's std::cerr is captured; after it rank 0 prints its own messages and every other rank's
// distinct ones (prefixed "[rank r] ") and exits with the lowest failing rank's status; the other
// ranks exit 0 (mpirun stops every process as soon as one exits non-zero, which could cut rank
// 0's report short; mpirun's own status is rank 0's). With one process nothing changes.
// A rank that fails tells the others at once (mpi::FailureNotice): they poll heard() between
// their runs and, once it is true, take no more points and come to the gather.
class RankGuard {
 public:
  explicit RankGuard(const simulation::mpi::World& w) : world_(w) {
    if (!multi()) return;
    saved_ = std::cerr.rdbuf(captured_.rdbuf());
    notice_ = std::make_unique<simulation::mpi::FailureNotice>(w);
  }
  RankGuard(const RankGuard&) = delete;
  RankGuard& operator=(const RankGuard&) = delete;
  ~RankGuard() { release(); }
  bool multi() const { return world_.active && world_.size > 1; }

  /// The notice every gather of this run settles (null with one process).
  simulation::mpi::FailureNotice* notice() { return notice_.get(); }
  /// Whether another rank has failed (polled between runs: SweepOptions::stop).
  bool heard() { return notice_ && notice_->heard(); }

  /// After this rank's share: when a notice cut it short, says so (rank 0's stderr is the
  /// report; `records` are the share's, null for the runs not done).
  void note_cut(const nlohmann::json& records) {
    if (!notice_ || !notice_->heard()) return;
    std::size_t done = 0;
    for (const auto& r : records) done += r.is_null() ? 0 : 1;
    if (done == records.size()) return;
    std::cerr << "mmca sweep: note: rank " << world_.rank << " stopped after " << done << " of its "
              << records.size() << " runs: another rank failed\n";
  }

  /// Runs `gather` (the gather of this rank's share); a failed rank's RankFailure is reported
  /// and becomes a Stop with the run's exit status.
  template <typename F>
  auto gather(F&& gather) {
    gathered_ = true;
    try {
      auto out = gather();
      release();
      return out;
    } catch (const simulation::mpi::RankFailure& f) {
      throw Stop{report(f)};
    }
  }

  /// This rank stops with `status` (its message written to std::cerr): before the gather it
  /// brings both to the gather. Returns the run's exit status.
  int stop(int status) {
    if (!multi() || gathered_) {
      // After the gather (an error every rank throws alike, e.g. the records too large for
      // rank 0, or rank 0's output): rank 0 reports it, the others exit 0 as after a failure.
      release();
      return multi() && world_.rank != 0 ? kExitOk : status;
    }
    gathered_ = true;
    std::string text;
    try {
      text = captured_.str();
    } catch (const std::exception&) {  // bad_alloc: the gather still, with the status alone
    }
    try {
      simulation::mpi::gather_shares(world_, {status, std::move(text)}, notice_.get());
    } catch (const simulation::mpi::RankFailure& f) {
      return report(f);
    }
    return status;  // not reached: a failed share always throws
  }

  struct Stop {
    int status;
  };

 private:
  void release() {
    if (saved_ == nullptr) return;
    std::cerr.rdbuf(saved_);
    saved_ = nullptr;
    if (world_.rank == 0) std::cerr << captured_.str() << std::flush;
  }
  int report(const simulation::mpi::RankFailure& f) {
    const std::string own = captured_.str();
    release();
    std::vector<std::string> shown{own};
    const bool root_failed = !f.errors.empty() && f.errors.front().first == 0;
    for (const auto& [rank, error] : f.errors) {
      // A message only rank 0 prints (the spec's diagnostics) is not in another rank's text:
      // said by rank 0 when it failed too, else named by the status.
      if (error.empty() && root_failed) continue;
      const std::string text = error.empty() ? "mmca sweep: error: stopped (exit status " +
                                                   std::to_string(f.status) + ")"
                                             : error;
      if (std::find(shown.begin(), shown.end(), text) != shown.end()) continue;
      shown.push_back(text);
      std::istringstream lines(text);
      for (std::string line; std::getline(lines, line);)
        std::cerr << "[rank " << rank << "] " << line << "\n";
    }
    return world_.rank == 0 ? f.status : kExitOk;
  }

  simulation::mpi::World world_;
  std::ostringstream captured_;
  std::streambuf* saved_ = nullptr;
  bool gathered_ = false;
  std::unique_ptr<simulation::mpi::FailureNotice> notice_;
};

// --rank-times PREFIX: what this rank's share cost, written to PREFIX.<rank> after the gather
// (one line of "key value" pairs: rank, ranks, runs, cpu_s — the process's CPU seconds, all
// threads, while the share ran — wall_s of the share, and share_end_s, gather_end_s on the
// steady clock, which one machine's processes share). bench/sweep/scaling.sh reads them: the
// imbalance max(cpu_s) / mean(cpu_s) holds under load, where wall times do not.
class ShareTimes {
 public:
  void start() {
    cpu0_ = cpu_now();
    wall0_ = steady_now();
  }
  void share_done(std::size_t runs) {
    runs_ = runs;
    cpu_ = cpu_now() - cpu0_;
    share_end_ = steady_now();
  }
  void gathered() { gather_end_ = steady_now(); }
  /// After the sweep's output (and on a rank other than 0 after the gather): writes
  /// PREFIX.<rank>, nothing for an empty prefix, and returns `status`. A file that cannot be
  /// written is a warning on stderr and leaves `status` alone: a diagnostic option does not
  /// cost the sweep its output, and no rank exits non-zero for it (mpirun would stop rank 0,
  /// perhaps while it still writes the output).
  int write_after(const std::string& prefix, const simulation::mpi::World& w, int status) const {
    try {
      write(prefix, w);
    } catch (const std::exception& e) {
      std::cerr << "mmca sweep: warning: --rank-times: " << e.what() << "\n";
    }
    return status;
  }
  /// Writes PREFIX.<rank> (nothing for an empty prefix); throws ir::OutputError.
  void write(const std::string& prefix, const simulation::mpi::World& w) const {
    if (prefix.empty()) return;
    char line[256];
    std::snprintf(line, sizeof line,
                  "rank %d ranks %d runs %zu cpu_s %.6f wall_s %.6f share_end_s %.6f "
                  "gather_end_s %.6f\n",
                  w.rank, w.size, runs_, cpu_, share_end_ - wall0_, share_end_, gather_end_);
    write_file_atomically(prefix + "." + std::to_string(w.rank), line);
  }

 private:
  static double cpu_now() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  static double steady_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  double cpu0_ = 0, wall0_ = 0, cpu_ = 0, share_end_ = 0, gather_end_ = 0;
  std::size_t runs_ = 0;
};

}  // namespace mmca::tools
