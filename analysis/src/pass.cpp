// The pass registry and the names of property kinds and statuses.
#include "mmca/analysis/pass.hpp"

#include "mmca/analysis/discrete.hpp"
#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/reach_pass.hpp"

namespace mmca::analysis {

const char* property_kind_name(PropertyKind kind) {
  switch (kind) {
    case PropertyKind::Safe:
      return "SAFE";
    case PropertyKind::Reach:
      return "REACH";
    case PropertyKind::Sweep:
      return "SWEEP";
  }
  return "?";
}

const char* property_status_name(PropertyStatus status) {
  switch (status) {
    case PropertyStatus::Passed:
      return "passed";
    case PropertyStatus::Failed:
      return "failed";
    case PropertyStatus::NotChecked:
      return "not_checked";
  }
  return "?";
}

std::vector<std::unique_ptr<Pass>> default_passes() {
  std::vector<std::unique_ptr<Pass>> passes;
  passes.push_back(std::make_unique<DiscretePass>());
  passes.push_back(std::make_unique<GuardPass>());
  passes.push_back(std::make_unique<ReachPass>());
  return passes;
}

}  // namespace mmca::analysis
