// The state a primitive reads and writes: a fixed set of channels, each a short vector of
// doubles with an `updated` flag and a time stamp.
//
// This generalizes the seed paper's JointState (pumajoints[6] + update_puma, platformcoord[3] +
// update_platform): the interface defines the channel layout (for Puma560_XR4000 the command
// channels are arm[6] in rad and platform[3] in m, m, rad), and a primitive sets `updated` only
// on the channels it computed this cycle, so the platform can be commanded at its own, lower
// rate. A State has fixed capacity and no heap storage: copying it in a control cycle is a memcpy.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mmca::runtime {

inline constexpr int kMaxChannels = 8;
inline constexpr int kMaxChannelSize = 16;

/// One channel of an interface: name, number of elements and nominal update rate (Hz; 0 = every
/// cycle).
struct ChannelSpec {
  std::string name;
  int size = 0;
  double rate_hz = 0.0;
};

class State {
 public:
  State() = default;
  /// A state with the given layout, all values 0, no channel updated. Throws
  /// std::invalid_argument when the layout exceeds kMaxChannels or kMaxChannelSize.
  explicit State(std::span<const ChannelSpec> layout);
  explicit State(const std::vector<ChannelSpec>& layout)
      : State(std::span<const ChannelSpec>(layout)) {}

  int channel_count() const { return count_; }
  int size(int c) const { return size_[c]; }
  std::span<double> values(int c) { return {v_[c].data(), static_cast<std::size_t>(size_[c])}; }
  std::span<const double> values(int c) const {
    return {v_[c].data(), static_cast<std::size_t>(size_[c])};
  }
  double& at(int c, int i) { return v_[c][i]; }
  double at(int c, int i) const { return v_[c][i]; }

  /// Set by whoever produced new values for channel c this cycle.
  bool updated(int c) const { return updated_[c]; }
  void set_updated(int c, bool updated = true) { updated_[c] = updated; }
  void clear_updated() { updated_.fill(false); }

  /// Time (s, engine clock) at which channel c's values were produced or received.
  double stamp(int c) const { return stamp_[c]; }
  void set_stamp(int c, double t_s) { stamp_[c] = t_s; }

  /// True when every value of every updated channel is finite (the engine's NaN check).
  bool updated_values_finite() const;
  /// Total number of elements over all channels.
  int total_size() const;

 private:
  int count_ = 0;
  std::array<int, kMaxChannels> size_{};
  std::array<std::array<double, kMaxChannelSize>, kMaxChannels> v_{};
  std::array<bool, kMaxChannels> updated_{};
  std::array<double, kMaxChannels> stamp_{};
};

/// Index of the channel called `name` in `layout`, or -1.
int find_channel(std::span<const ChannelSpec> layout, const std::string& name);

}  // namespace mmca::runtime
