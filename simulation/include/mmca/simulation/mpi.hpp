// Distributing a sweep over MPI ranks. A process started by an MPI launcher (mpirun, srun:
// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK in the environment) joins MPI_COMM_WORLD; any other
// process is one rank of one and never touches MPI. Built without MPI (MMCA_WITH_MPI=OFF or no
// MPI found), every process is rank 0 of 1.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace mmca::simulation::mpi {

struct World {
  int rank = 0;
  int size = 1;
  bool active = false;  // MPI was initialised
};

/// Initialises MPI on first use when launched by mpirun/srun (finalised at exit).
World world();

/// True when this build has MPI.
bool available();

/// A failing rank's early word to the others, so that they stop taking points and come to the
/// gather instead of finishing a share for a sweep that will write nothing. Every rank makes one
/// before its share (all ranks or none: gather_shares settles it collectively) and keeps one
/// receive from any rank posted; a rank whose share fails sends every other rank a one-int
/// notice (gather_shares does, before the gather's first collective, so it reaches the others
/// at most one run of its threads after the failure). heard() tests the receive, at most once
/// per kPollInterval (a clock read otherwise): call it between runs, from the thread that
/// initialised MPI. A run in progress is never interrupted: a rank stops taking points after
/// the runs its threads are in. gather_shares then settles the notices: after the (status,
/// length) heads every rank knows which ranks failed, receives the notices still due to it,
/// completes its own sends (their buffer is free again; a completed send does not say the
/// notice was received, but every receiver's receive is posted from the start and it settles
/// too), and cancels its receive when no rank failed, so nothing is left pending
/// at MPI_Finalize. Without MPI (or one rank) it does nothing and heard() is false.
class FailureNotice {
 public:
  explicit FailureNotice(const World& world);
  ~FailureNotice();
  FailureNotice(const FailureNotice&) = delete;
  FailureNotice& operator=(const FailureNotice&) = delete;

  /// True once another rank's notice has arrived (and from then on).
  bool heard();
  /// Tells every other rank that this rank failed (once; non-blocking). gather_shares calls it
  /// for a failed share. Allocates nothing (the requests are reserved by the constructor), so it
  /// cannot throw before the gather's first collective.
  void announce() noexcept;
  /// gather_shares: `failed[r]` whether rank r's share failed (the heads, every rank alike).
  void settle(const std::vector<bool>& failed);

  /// The least time between two tests of the receive. A test of the pending receive costs
  /// 15–27 ns of CPU over shared memory (measured: 10^5 MPI_Test, vader and ob1), about a clock
  /// read, but a progress engine that polls sockets or a NIC costs more; 10 ms bounds it at
  /// 100 tests a second whatever the transport and however short the runs.
  static constexpr std::chrono::milliseconds kPollInterval{10};

 private:
  struct State;
  World world_;
  std::unique_ptr<State> state_;
  bool heard_ = false, announced_ = false, settled_ = false;
  std::chrono::steady_clock::time_point next_poll_{};
};

/// Gathers every rank's run records (arrays of objects with "index") on rank 0, in index
/// order; the other ranks get an empty array. Without MPI: `mine` itself. A rank's records travel
/// as JSON text of any length (64-bit sizes, sent in messages of at most kMaxMessage bytes, since
/// an MPI count is an int); when rank 0 cannot hold the sum of all ranks' texts in one string,
/// every rank throws the same std::runtime_error (with the sizes) before anything is sent.
/// A rank whose records cannot be written as text (a string that is not UTF-8) still reaches
/// the gather, with `error_status` and the reason: every rank then throws RankFailure.
/// `notice` (every rank's, or none) is settled by the gather (gather_shares).
nlohmann::json gather_runs(const World& world, nlohmann::json mine, int error_status = 1,
                           FailureNotice* notice = nullptr);

/// Every rank's bytes on rank 0: element r is rank r's `mine` (rank 0's own moved in), the
/// other ranks get an empty vector. Without MPI (or one rank): {mine}. The lengths are 64-bit and
/// travel first, so when rank 0 cannot hold them all every rank throws the same
/// std::runtime_error before anything is sent; the bytes go in messages of at most kMaxMessage.
std::vector<std::string> gather_bytes(const World& world, std::string mine,
                                      FailureNotice* notice = nullptr);

/// What one rank brings to the gather: its payload, or — status != 0 — the exit status it
/// stopped with and the text of its error. Every rank must call gather_shares exactly once,
/// failed or not: a rank that left early would leave the others waiting in the gather forever.
struct Share {
  int status = 0;
  std::string bytes;  // status 0: the payload; else the error's text
};

/// Thrown by gather_shares on every rank when some rank's share failed (no payload is sent
/// then). `status` is the lowest failing rank's; on rank 0 `errors` holds (rank, text) of every
/// failing rank in rank order, elsewhere it is empty.
class RankFailure : public std::runtime_error {
 public:
  RankFailure(int status, std::vector<std::pair<int, std::string>> errors);
  int status;
  std::vector<std::pair<int, std::string>> errors;
};

/// gather_bytes with failures: first every rank's (status, length) to every rank (one
/// Allgather), then either the payloads to rank 0 (all succeeded: as gather_bytes) or the error
/// texts to rank 0 and RankFailure everywhere. Without MPI (or one rank) the same on {mine}.
/// A rank that throws after the Allgather (bad_alloc while receiving) would leave its peers
/// waiting for ever: it aborts the job instead (MPI_Abort, status 2, the reason on stderr).
/// Waits pause (≤ 2 ms for the Allgather, ≤ 50 µs for the transfers) instead of spinning.
/// With `notice` (every rank's, or none): a failed share announces itself before the Allgather,
/// and the notices are settled after it. A rank that heard a notice may bring a cut share
/// (status 0): some rank failed, so its payload never travels.
std::vector<std::string> gather_shares(const World& world, Share mine,
                                       FailureNotice* notice = nullptr);

/// The largest MPI message of gather_runs: 1 GiB, well inside an int count.
inline constexpr std::size_t kMaxMessage = std::size_t{1} << 30;

/// The messages that carry `bytes` bytes: (offset, count) pairs covering [0, bytes) in order,
/// each count in (0, max_message]; none for 0 bytes.
std::vector<std::pair<std::uint64_t, int>> message_plan(std::uint64_t bytes,
                                                        std::size_t max_message = kMaxMessage);

/// The offset of each rank's text in rank 0's buffer and their sum; throws std::runtime_error
/// when the sum overflows 64 bits or exceeds `limit` (a std::string's max_size()).
std::pair<std::vector<std::uint64_t>, std::uint64_t> gather_offsets(
    const std::vector<std::uint64_t>& lengths, std::uint64_t limit);

}  // namespace mmca::simulation::mpi
