// Distributing a sweep over MPI ranks. A process started by an MPI launcher (mpirun, srun:
// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK in the environment) joins MPI_COMM_WORLD; any other
// process is one rank of one and never touches MPI. Built without MPI (MMCA_WITH_MPI=OFF or no
// MPI found), every process is rank 0 of 1.
#pragma once

#include <cstddef>
#include <cstdint>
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

/// Gathers every rank's run records (arrays of objects with "index") on rank 0, in index
/// order; the other ranks get an empty array. Without MPI: `mine` itself. A rank's records travel
/// as JSON text of any length (64-bit sizes, sent in messages of at most kMaxMessage bytes, since
/// an MPI count is an int); when rank 0 cannot hold the sum of all ranks' texts in one string,
/// every rank throws the same std::runtime_error (with the sizes) before anything is sent.
/// A rank whose records cannot be written as text (a string that is not UTF-8) still reaches
/// the gather, with `error_status` and the reason: every rank then throws RankFailure.
nlohmann::json gather_runs(const World& world, nlohmann::json mine, int error_status = 1);

/// Every rank's bytes on rank 0: element r is rank r's `mine` (rank 0's own moved in), the
/// other ranks get an empty vector. Without MPI (or one rank): {mine}. The lengths are 64-bit and
/// travel first, so when rank 0 cannot hold them all every rank throws the same
/// std::runtime_error before anything is sent; the bytes go in messages of at most kMaxMessage.
std::vector<std::string> gather_bytes(const World& world, std::string mine);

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
std::vector<std::string> gather_shares(const World& world, Share mine);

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
