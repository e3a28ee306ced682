#include "mmca/simulation/mpi.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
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

#ifdef MMCA_HAVE_MPI
namespace {
// Waits for a request without taking a core: a blocking MPI call polls its progress engine
// without pause (Open MPI's, even with mpi_yield_when_idle), so a rank that finished its share
// first kept one core busy until the slowest rank arrived (2 s of waiting in MPI_Allgather cost
// 1.28 s of CPU at load 7; with this loop 0.035 s). The pause grows from 50 µs to `cap`: a wait
// ends at most `cap` after its request completed. Open MPI makes progress on a transfer only
// inside PMPI_Test, so a large message sent in pieces (TCP, shared memory without CMA) moves
// one test's worth per pause: the transfers after the Iallgather, when every rank has arrived
// and none waits long, take kTransferCap.
constexpr auto kArrivalCap = std::chrono::microseconds(2000);
constexpr auto kTransferCap = std::chrono::microseconds(50);

void wait_patiently(MPI_Request& request, std::chrono::microseconds cap = kArrivalCap,
                    MPI_Status* status = MPI_STATUS_IGNORE) {
  auto pause = std::min(std::chrono::microseconds(50), cap);
  for (int done = 0;;) {
    PMPI_Test(&request, &done, status);
    if (done != 0) return;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, cap);
  }
}

// Inside the exchange a rank that throws (bad_alloc in receive_text) would leave the ranks it
// exchanges with waiting for ever in the Iallgather, their sends or receives, and itself in the
// exit barrier: such an error ends the whole job instead, with its message on stderr.
template <typename F>
void transfer_or_abort(const World& w, F&& transfer) {
  try {
    transfer();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmca sweep: error: rank %d failed in the gather (%s): aborting the job\n",
                 w.rank, e.what());
    PMPI_Abort(MPI_COMM_WORLD, 2);
  } catch (...) {
    std::fprintf(stderr, "mmca sweep: error: rank %d failed in the gather: aborting the job\n",
                 w.rank);
    PMPI_Abort(MPI_COMM_WORLD, 2);
  }
}

// At exit every rank meets the others before MPI_Finalize, whose own wait (a PMIx fence) costs
// ~11 % of a core while rank 0 writes the output.
void finalize() {
  MPI_Request barrier = MPI_REQUEST_NULL;
  PMPI_Ibarrier(MPI_COMM_WORLD, &barrier);
  wait_patiently(barrier);
  PMPI_Finalize();
}
}  // namespace
#endif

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
    std::atexit(finalize);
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

// The failure notices (FailureNotice): one int from a failing rank to every other, on a tag of
// their own (the gather's transfers use tag 0).
#ifdef MMCA_HAVE_MPI
namespace {
constexpr int kNoticeTag = 1;

// A notice without a failed share behind it would let a rank bring a cut share to a gather
// that then succeeds: not possible by construction (gather_shares announces failed shares
// only), so a rank that finds one stops the job rather than write a partial sweep.
[[noreturn]] void broken_notice(const World& w, const char* what) {
  std::fprintf(stderr, "mmca sweep: error: rank %d: %s: aborting the job\n", w.rank, what);
  PMPI_Abort(MPI_COMM_WORLD, 2);
  std::abort();  // not reached
}
}  // namespace

struct FailureNotice::State {
  int word = 0;                          // the notice received (its sender's rank)
  int mine = 0;                          // the notice this rank sends
  MPI_Request watch = MPI_REQUEST_NULL;  // the receive from any rank
  int source = -1;                       // the rank the watch heard
  std::vector<MPI_Request> sends;
};
#else
struct FailureNotice::State {};
#endif

FailureNotice::FailureNotice(const World& w) : world_(w) {
  if (!world_.active || world_.size == 1) return;
#ifdef MMCA_HAVE_MPI
  state_ = std::make_unique<State>();
  // Sized here, so that announce (on a failed share, perhaps out of memory, before the gather)
  // cannot throw: an exception there would leave the other ranks in the Allgather for ever.
  state_->sends.reserve(static_cast<std::size_t>(world_.size - 1));
  PMPI_Irecv(&state_->word, 1, MPI_INT, MPI_ANY_SOURCE, kNoticeTag, MPI_COMM_WORLD, &state_->watch);
#endif
}

FailureNotice::~FailureNotice() {
#ifdef MMCA_HAVE_MPI
  // Not settled: the gather was not reached (a rank that throws past it aborts the job), so
  // nothing will match; the requests are released, not waited for.
  if (!state_ || settled_) return;
  if (state_->watch != MPI_REQUEST_NULL) {
    PMPI_Cancel(&state_->watch);
    PMPI_Request_free(&state_->watch);
  }
  for (auto& q : state_->sends) PMPI_Request_free(&q);
#endif
}

bool FailureNotice::heard() {
  if (heard_ || !state_ || settled_) return heard_;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_poll_) return false;
  next_poll_ = now + kPollInterval;
#ifdef MMCA_HAVE_MPI
  int done = 0;
  MPI_Status status;
  PMPI_Test(&state_->watch, &done, &status);
  if (done != 0) {
    heard_ = true;
    state_->source = status.MPI_SOURCE;
  }
#endif
  return heard_;
}

void FailureNotice::announce() noexcept {
  if (!state_ || announced_ || settled_) return;
  announced_ = true;
#ifdef MMCA_HAVE_MPI
  state_->mine = world_.rank;
  for (int r = 0; r < world_.size; ++r) {
    if (r == world_.rank) continue;
    state_->sends.push_back(MPI_REQUEST_NULL);  // within the reserved capacity: no allocation
    PMPI_Isend(&state_->mine, 1, MPI_INT, r, kNoticeTag, MPI_COMM_WORLD, &state_->sends.back());
  }
#endif
}

void FailureNotice::settle(const std::vector<bool>& failed) {
  if (!state_ || settled_) return;
  settled_ = true;
#ifdef MMCA_HAVE_MPI
  // Every failed rank announced before the heads' Allgather: one notice from each other one is
  // due here (the watch may have taken one of them already).
  std::vector<int> due;
  for (std::size_t r = 0; r < failed.size(); ++r)
    if (failed[r] && static_cast<int>(r) != world_.rank) due.push_back(static_cast<int>(r));
  if (due.empty()) {
    if (heard_) broken_notice(world_, "a failure notice from a rank whose share did not fail");
    PMPI_Cancel(&state_->watch);
    wait_patiently(state_->watch, kTransferCap);
  } else {
    if (state_->watch != MPI_REQUEST_NULL) {
      MPI_Status status;
      wait_patiently(state_->watch, kTransferCap, &status);
      state_->source = status.MPI_SOURCE;
    }
    if (std::find(due.begin(), due.end(), state_->source) == due.end())
      broken_notice(world_, "a failure notice from a rank whose share did not fail");
    for (int r : due) {
      if (r == state_->source) continue;
      MPI_Request q = MPI_REQUEST_NULL;
      PMPI_Irecv(&state_->word, 1, MPI_INT, r, kNoticeTag, MPI_COMM_WORLD, &q);
      wait_patiently(q, kTransferCap);
    }
  }
  for (auto& q : state_->sends) wait_patiently(q, kTransferCap);
#else
  (void)failed;
#endif
}

RankFailure::RankFailure(int s, std::vector<std::pair<int, std::string>> e)
    : std::runtime_error(e.empty() ? std::string("a rank of the sweep failed") : e.front().second),
      status(s),
      errors(std::move(e)) {}

#ifdef MMCA_HAVE_MPI
namespace {
// A text of any length as messages of at most kMaxMessage bytes (an MPI count is an int: one
// message would overflow past 2 GiB, ~5 million runs per rank).
void send_text(const std::string& text) {
  for (const auto& [off, count] : message_plan(text.size())) {
    MPI_Request r = MPI_REQUEST_NULL;
    PMPI_Isend(text.data() + off, count, MPI_CHAR, 0, 0, MPI_COMM_WORLD, &r);
    wait_patiently(r, kTransferCap);
  }
}

std::string receive_text(int from, std::uint64_t length) {
  std::string text(length, '\0');
  for (const auto& [off, count] : message_plan(length)) {
    MPI_Request r = MPI_REQUEST_NULL;
    PMPI_Irecv(text.data() + off, count, MPI_CHAR, from, 0, MPI_COMM_WORLD, &r);
    wait_patiently(r, kTransferCap);
  }
  return text;
}

// Statuses travel as 64-bit two's complement in the (status, length) heads.
std::uint64_t encode_status(int s) {
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(s));
}
int decode_status(std::uint64_t v) {
  return static_cast<int>(static_cast<std::int64_t>(v));
}
}  // namespace
#endif

std::vector<std::string> gather_shares(const World& w, Share mine, FailureNotice* notice) {
  std::vector<std::string> out;
  if (!w.active || w.size == 1) {
    if (mine.status != 0) throw RankFailure(mine.status, {{0, std::move(mine.bytes)}});
    out.push_back(std::move(mine.bytes));
    return out;
  }
#ifdef MMCA_HAVE_MPI
  const auto n = static_cast<std::size_t>(w.size);
  const bool failed = mine.status != 0;
  if (failed && notice != nullptr) notice->announce();  // the others stop taking points
  // Every rank's (status, length) on every rank, so all of them take the same branch below and
  // every send has its receive: none is left waiting, whichever rank failed.
  const std::uint64_t head[2] = {encode_status(mine.status),
                                 w.rank == 0 && !failed ? 0 : mine.bytes.size()};
  std::vector<std::uint64_t> heads, lens;
  std::vector<bool> failed_ranks;
  // Everything the rank allocates from here to the payloads is allocated here, before the
  // Allgather: a rank that could not hold it would not arrive, so it aborts the job.
  transfer_or_abort(w, [&] {
    heads.resize(2 * n);
    failed_ranks.resize(n);
    lens.resize(n);
    MPI_Request request = MPI_REQUEST_NULL;
    PMPI_Iallgather(head, 2, MPI_UINT64_T, heads.data(), 2, MPI_UINT64_T, MPI_COMM_WORLD, &request);
    wait_patiently(request);
  });
  std::size_t first = n;  // the lowest failing rank
  for (std::size_t r = 0; r < n; ++r) {
    failed_ranks[r] = heads[2 * r] != 0;
    if (failed_ranks[r] && first == n) first = r;
  }
  if (notice != nullptr) transfer_or_abort(w, [&] { notice->settle(failed_ranks); });
  if (first < n) {  // only the error texts travel, to rank 0
    std::vector<std::pair<int, std::string>> errors;
    transfer_or_abort(w, [&] {
      if (w.rank != 0 && failed) send_text(mine.bytes);
      for (std::size_t r = 0; w.rank == 0 && r < n; ++r)
        if (heads[2 * r] != 0)
          errors.emplace_back(
              static_cast<int>(r),
              r == 0 ? std::move(mine.bytes) : receive_text(static_cast<int>(r), heads[2 * r + 1]));
    });
    throw RankFailure(decode_status(heads[2 * first]), std::move(errors));
  }
  for (std::size_t r = 0; r < n; ++r) lens[r] = heads[2 * r + 1];
  // Every rank knows every length, so when rank 0 cannot hold them all, every rank throws the
  // same error before any byte is sent (none waits for a receive that never comes).
  (void)gather_offsets(lens, std::string().max_size());
  transfer_or_abort(w, [&] {
    if (w.rank != 0) {
      send_text(mine.bytes);
      return;
    }
    out.resize(n);
    out[0] = std::move(mine.bytes);
    for (std::size_t r = 1; r < n; ++r) out[r] = receive_text(static_cast<int>(r), lens[r]);
  });
  return out;
#else
  (void)notice;
  if (mine.status != 0) throw RankFailure(mine.status, {{0, std::move(mine.bytes)}});
  out.push_back(std::move(mine.bytes));
  return out;
#endif
}

std::vector<std::string> gather_bytes(const World& w, std::string mine, FailureNotice* notice) {
  return gather_shares(w, Share{0, std::move(mine)}, notice);
}

nlohmann::json gather_runs(const World& w, nlohmann::json mine, int error_status,
                           FailureNotice* notice) {
  std::vector<nlohmann::json> all_runs;
  all_runs.reserve(mine.size() * static_cast<std::size_t>(std::max(1, w.size)));
  if (!w.active || w.size == 1) {
    move_into(all_runs, std::move(mine));
    return sorted(std::move(all_runs));
  }
  // JSON text round-trips doubles exactly, so rank 0 sees the very values the ranks computed.
  // Rank 0 keeps its own records as they are (no text, no parse).
  Share share;
  try {
    if (w.rank != 0) share.bytes = mine.dump();
  } catch (const std::exception& e) {
    share = {error_status, std::string("mmca sweep: error: ") + e.what() + "\n"};
  }
  if (w.rank == 0) move_into(all_runs, std::move(mine));
  const auto texts = gather_shares(w, std::move(share), notice);
  if (w.rank != 0) return nlohmann::json::array();
  for (std::size_t r = 1; r < texts.size(); ++r)
    move_into(all_runs, nlohmann::json::parse(texts[r]));
  return sorted(std::move(all_runs));
}

}  // namespace mmca::simulation::mpi
