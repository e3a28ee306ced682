#include "mmca/runtime/state.hpp"

#include <cmath>
#include <stdexcept>

namespace mmca::runtime {

State::State(std::span<const ChannelSpec> layout) {
  if (layout.size() > static_cast<std::size_t>(kMaxChannels)) {
    throw std::invalid_argument("State: " + std::to_string(layout.size()) + " channels, at most " +
                                std::to_string(kMaxChannels) + " supported");
  }
  count_ = static_cast<int>(layout.size());
  for (int c = 0; c < count_; ++c) {
    const ChannelSpec& spec = layout[static_cast<std::size_t>(c)];
    if (spec.size < 0 || spec.size > kMaxChannelSize) {
      throw std::invalid_argument("State: channel '" + spec.name + "' has " +
                                  std::to_string(spec.size) + " elements, expected 0.." +
                                  std::to_string(kMaxChannelSize));
    }
    size_[c] = spec.size;
  }
}

bool State::updated_values_finite() const {
  for (int c = 0; c < count_; ++c) {
    if (!updated_[c]) continue;
    for (int i = 0; i < size_[c]; ++i) {
      if (!std::isfinite(v_[c][i])) return false;
    }
  }
  return true;
}

int State::total_size() const {
  int n = 0;
  for (int c = 0; c < count_; ++c) n += size_[c];
  return n;
}

int find_channel(std::span<const ChannelSpec> layout, const std::string& name) {
  for (std::size_t c = 0; c < layout.size(); ++c) {
    if (layout[c].name == name) return static_cast<int>(c);
  }
  return -1;
}

}  // namespace mmca::runtime
