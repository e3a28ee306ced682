#include "mmca/simulation/mpi.hpp"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef MMCA_HAVE_MPI
// The calls go through the profiling names (PMPI_*): IPOPT's sequential MUMPS, linked into the
// same binary, exports stub MPI_Init, MPI_Comm_rank and MPI_Finalize that would shadow Open
// MPI's (every rank would think it is rank 0).
#include <mpi.h>
#endif

namespace mmca::simulation::mpi {

namespace {
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

// The records in index order, moved rather than copied (10^5 runs are ~40 MB of JSON); the
// threaded run already has them in order.
nlohmann::json sorted(std::vector<nlohmann::json> v) {
  const auto by_index = [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["index"].get<std::size_t>() < b["index"].get<std::size_t>();
  };
  if (!std::is_sorted(v.begin(), v.end(), by_index)) std::stable_sort(v.begin(), v.end(), by_index);
  nlohmann::json out = nlohmann::json::array();
  for (auto& r : v) out.push_back(std::move(r));
  return out;
}

void move_into(std::vector<nlohmann::json>& v, nlohmann::json&& runs) {
  for (auto& r : runs) v.push_back(std::move(r));
}
}  // namespace

bool available() {
#ifdef MMCA_HAVE_MPI
  return true;
#else
  return false;
#endif
}

World world() {
  static const World w = [] {
    World out;
#ifdef MMCA_HAVE_MPI
    if (!launched_by_mpi()) return out;
    int provided = 0;
    if (PMPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      return out;
    std::atexit([] { PMPI_Finalize(); });
    PMPI_Comm_rank(MPI_COMM_WORLD, &out.rank);
    PMPI_Comm_size(MPI_COMM_WORLD, &out.size);
    out.active = true;
#else
    (void)launched_by_mpi;
#endif
    return out;
  }();
  return w;
}

std::vector<std::pair<std::uint64_t, int>> message_plan(std::uint64_t bytes,
                                                        std::size_t max_message) {
  if (max_message == 0 || max_message > static_cast<std::size_t>(INT_MAX))
    throw std::invalid_argument("message_plan: the message size must be in [1, INT_MAX]");
  std::vector<std::pair<std::uint64_t, int>> plan;
  for (std::uint64_t off = 0; off < bytes; off += max_message)
    plan.emplace_back(off, static_cast<int>(std::min<std::uint64_t>(max_message, bytes - off)));
  return plan;
}

std::pair<std::vector<std::uint64_t>, std::uint64_t> gather_offsets(
    const std::vector<std::uint64_t>& lengths, std::uint64_t limit) {
  std::vector<std::uint64_t> offs;
  std::uint64_t total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offs.push_back(total);
    if (lengths[r] > limit - total)  // total + lengths[r] > limit, without overflow
      throw std::runtime_error(
          "the sweep's records are too large to gather on rank 0: " + std::to_string(lengths[r]) +
          " bytes from rank " + std::to_string(r) + " after " + std::to_string(total) +
          " bytes exceed the limit of " + std::to_string(limit) + " bytes");
    total += lengths[r];
  }
  return {offs, total};
}

std::vector<std::string> gather_bytes(const World& w, std::string mine) {
  std::vector<std::string> out;
  if (!w.active || w.size == 1) {
    out.push_back(std::move(mine));
    return out;
  }
#ifdef MMCA_HAVE_MPI
  // The lengths are 64-bit and a text travels in messages of at most kMaxMessage bytes (an MPI
  // count is an int: a single MPI_Gatherv would overflow past 2 GiB, ~5 million runs per rank).
  std::uint64_t len = w.rank == 0 ? 0 : mine.size();
  std::vector<std::uint64_t> lens(static_cast<std::size_t>(w.size));
  PMPI_Allgather(&len, 1, MPI_UINT64_T, lens.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD);
  // Every rank knows every length, so when rank 0 cannot hold them all, every rank throws the
  // same error before any byte is sent (none waits for a receive that never comes).
  (void)gather_offsets(lens, std::string().max_size());
  if (w.rank != 0) {
    for (const auto& [off, count] : message_plan(len))
      PMPI_Send(mine.data() + off, count, MPI_CHAR, 0, 0, MPI_COMM_WORLD);
    return out;
  }
  out.resize(static_cast<std::size_t>(w.size));
  out[0] = std::move(mine);
  for (int r = 1; r < w.size; ++r) {
    auto& text = out[static_cast<std::size_t>(r)];
    text.resize(lens[static_cast<std::size_t>(r)]);
    for (const auto& [off, count] : message_plan(text.size()))
      PMPI_Recv(text.data() + off, count, MPI_CHAR, r, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  return out;
#else
  out.push_back(std::move(mine));
  return out;
#endif
}

nlohmann::json gather_runs(const World& w, nlohmann::json mine) {
  std::vector<nlohmann::json> all_runs;
  all_runs.reserve(mine.size() * static_cast<std::size_t>(std::max(1, w.size)));
  if (!w.active || w.size == 1) {
    move_into(all_runs, std::move(mine));
    return sorted(std::move(all_runs));
  }
  // JSON text round-trips doubles exactly, so rank 0 sees the very values the ranks computed.
  // Rank 0 keeps its own records as they are (no text, no parse).
  std::string text = w.rank == 0 ? std::string() : mine.dump();
  if (w.rank == 0) move_into(all_runs, std::move(mine));
  const auto texts = gather_bytes(w, std::move(text));
  if (w.rank != 0) return nlohmann::json::array();
  for (std::size_t r = 1; r < texts.size(); ++r)
    move_into(all_runs, nlohmann::json::parse(texts[r]));
  return sorted(std::move(all_runs));
}

}  // namespace mmca::simulation::mpi
