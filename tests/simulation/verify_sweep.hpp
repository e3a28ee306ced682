// The sweep pass alone through run_verify, on a spec file (the simulation suite's VERIFY tests).
#pragma once

#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <vector>

#include "mmca/analysis/verify.hpp"
#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/verify_pass.hpp"

namespace mmca::simulation::test {

inline analysis::VerifyReport verify_with_sweep(const std::string& path) {
  auto c = compiler::compile_file(path);
  REQUIRE(c.program);
  std::vector<std::unique_ptr<analysis::Pass>> passes;
  passes.push_back(simulation::make_sweep_pass({path, {}}));
  return analysis::run_verify(*c.program, {}, passes);
}

}  // namespace mmca::simulation::test
