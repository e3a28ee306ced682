#include "mmca/simulation/mpi.hpp"

#include <algorithm>
#include <cstdlib>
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

nlohmann::json gather_runs(const World& w, nlohmann::json mine) {
  std::vector<nlohmann::json> all_runs;
  all_runs.reserve(mine.size() * static_cast<std::size_t>(std::max(1, w.size)));
  if (!w.active || w.size == 1 || w.rank == 0) move_into(all_runs, std::move(mine));
  if (!w.active || w.size == 1) return sorted(std::move(all_runs));
#ifdef MMCA_HAVE_MPI
  // JSON text round-trips doubles exactly, so rank 0 sees the very values the ranks computed.
  // Rank 0 keeps its own records as they are (no text, no parse).
  // NOLINTNEXTLINE(bugprone-use-after-move): moved above only on rank 0, which does not read it
  const std::string text = w.rank == 0 ? std::string() : mine.dump();
  int len = static_cast<int>(text.size());
  std::vector<int> lens(static_cast<std::size_t>(w.size)), offs(static_cast<std::size_t>(w.size));
  PMPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (w.rank == 0) {
    int total = 0;
    for (int r = 0; r < w.size; ++r) {
      offs[static_cast<std::size_t>(r)] = total;
      total += lens[static_cast<std::size_t>(r)];
    }
    all.resize(static_cast<std::size_t>(total));
  }
  PMPI_Gatherv(text.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, 0,
               MPI_COMM_WORLD);
  if (w.rank != 0) return nlohmann::json::array();
  for (int r = 1; r < w.size; ++r) {
    const auto* first = all.data() + offs[static_cast<std::size_t>(r)];
    move_into(all_runs, nlohmann::json::parse(first, first + lens[static_cast<std::size_t>(r)]));
  }
  return sorted(std::move(all_runs));
#else
  return sorted(std::move(all_runs));
#endif
}

}  // namespace mmca::simulation::mpi
