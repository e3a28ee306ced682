// The engine's per-automaton slot and its fault cell, shared by the engine's source files:
// engine.cpp (construction, access), engine_loop.cpp (running and stopping), engine_wake.cpp
// (one wake-up of the loop), engine_swap.cpp (the reconfiguration mailboxes).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "mmca/runtime/engine.hpp"

namespace mmca::runtime {

struct Engine::FaultCell {
  std::atomic<bool> set{false};
  FaultKind kind = FaultKind::None;
  int automaton = -1;
  int node = -1;
  std::int64_t t_ns = 0;
  std::array<char, 384> message{};
};

struct Engine::Slot {
  struct ProgramSwap {
    std::unique_ptr<Automaton> automaton;
    int generation = 0;
  };
  struct NodeSwap {
    std::unique_ptr<Primitive> primitive;
    Automaton::EntryChecks checks;  // the replacement node's ENTRY ranges, its own bounds
    int node = -1;
    int generation = 0;
  };
  struct Injection {
    std::array<char, 64> name{};
  };

  // control thread
  std::unique_ptr<Automaton> current;
  int generation = 0;
  std::int64_t period_ns = 0;
  std::int64_t next_ns = 0;
  std::int64_t prev_wake_ns = -1;
  std::uint64_t streak = 0;
  bool ended = false;
  int last_event = -1;
  int last_event_node = -1;
  std::int64_t last_event_ns = 0;
  ProgramSwap deferred;

  // statistics (written by the control thread, read anywhere)
  LatencyHistogram latency;
  LatencyHistogram exec;
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> overruns{0};
  std::atomic<std::uint64_t> missed{0};
  std::atomic<std::uint64_t> max_streak{0};
  std::atomic<std::int64_t> period_min{std::numeric_limits<std::int64_t>::max()};
  std::atomic<std::int64_t> period_max{0};
  std::atomic<std::int64_t> period_sum{0};
  std::atomic<std::uint64_t> period_count{0};

  // status, published under a sequence lock
  std::atomic<std::uint32_t> seq{0};
  std::atomic<int> st_node{-1};
  std::atomic<int> st_generation{0};
  std::atomic<int> st_event{-1};
  std::atomic<int> st_event_node{-1};
  std::atomic<std::int64_t> st_t{0};
  std::atomic<std::int64_t> st_entry{0};
  std::atomic<std::int64_t> st_event_t{0};
  std::atomic<bool> st_ended{false};

  // mailboxes
  // Objects travel through them as std::unique_ptr: whatever is still queued when the slot goes
  // is freed by the queue's storage.
  SpscQueue<ProgramSwap> swap_in{4};
  SpscQueue<std::unique_ptr<Automaton>> retired{16};
  SpscQueue<NodeSwap> node_in{16};
  SpscQueue<NodeSwap> prim_retired{64};  // replaced primitives and their entry checks
  SpscQueue<Injection> events_in{16};

  // non-control side, under Engine::mutex_
  const PrimitiveRegistry* registry = nullptr;
  AutomatonOptions options;
  std::vector<std::shared_ptr<const ir::Program>> programs;  // by generation
  const Automaton* latest = nullptr;                         // latest submitted (not owned)
  int latest_generation = 0;
};

}  // namespace mmca::runtime
