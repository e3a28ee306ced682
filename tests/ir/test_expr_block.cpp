// ExprBlock (several trees, one register program, shared subexpressions once) against the
// recursive reference evaluator of random_expr.hpp, bit for bit.
#include <catch2/catch.hpp>

#include <cmath>

#include "alloc_counter.hpp"
#include "mmca/ir/expr_block.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {
bool same_bits(double got, double want) {
  return test::same_value(got, want) &&
         (std::isnan(want) || std::signbit(got) == std::signbit(want));
}

// Outputs built from a small pool of random subtrees, so that many of them share subexpressions
// (the case the block is for), plus a few unrelated trees.
std::vector<Expr> sharing_outputs(test::ExprGen& gen) {
  std::vector<Expr> pool;
  pool.reserve(4);
  for (int i = 0; i < 4; ++i) pool.push_back(gen.arith(2));
  auto any_of_pool = [&] { return pool[static_cast<std::size_t>(gen.pick(0, 3))]; };
  std::vector<Expr> out;
  const int n = gen.pick(1, 6);
  for (int i = 0; i < n; ++i) {
    switch (gen.pick(0, 3)) {
      case 0:
        out.push_back(make_op(Op::Mul, {any_of_pool(), any_of_pool()}));
        break;
      case 1:
        out.push_back(make_op(Op::Add, {any_of_pool(), make_op(Op::Neg, {any_of_pool()}),
                                        make_const(gen.real(-2, 2))}));
        break;
      case 2:
        out.push_back(make_op(Op::Sub, {make_const(1.5), any_of_pool()}));
        break;
      default:
        out.push_back(gen.any());
    }
  }
  return out;
}
}  // namespace

TEST_CASE("ExprBlock agrees bit for bit with a recursive tree evaluator on 3000 random blocks",
          "[expr][block]") {
  test::GenOptions opt;
  opt.max_depth = 5;
  test::ExprGen gen(2026, opt);
  long checked = 0, finite = 0;
  std::size_t block_size = 0, separate_size = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::vector<Expr> outs = sharing_outputs(gen);
    const ExprBlock block(outs);
    REQUIRE(block.outputs() == outs.size());
    block_size += block.size();
    std::size_t alone = 0;  // each output in a block of its own
    for (const auto& e : outs) alone += ExprBlock(std::span(&e, 1)).size();
    REQUIRE(block.size() <= alone);
    separate_size += alone;
    std::vector<double> out(outs.size()), regs(block.scratch_size());
    for (int k = 0; k < 6; ++k) {
      std::vector<double> x{gen.real(-3, 3), gen.real(-3, 3), gen.real(-3, 3)};
      std::vector<double> u{gen.real(-1, 1), gen.real(-1, 1)};
      if (k == 0) x = {0, 0, 0};  // 0/0, log(0), pow(0, -1)
      block.eval({x, u, 2}, out, regs);
      for (std::size_t j = 0; j < outs.size(); ++j) {
        const double want = test::tree_eval(outs[j], x, u, 2);
        ++checked;
        if (std::isfinite(want)) ++finite;
        if (!same_bits(out[j], want)) {
          INFO(to_string(outs[j], {}) << ": block " << out[j] << ", tree " << want);
          REQUIRE(same_bits(out[j], want));
        }
      }
    }
  }
  CHECK(checked > 30000);
  CHECK(finite > checked / 2);
  // the pool's subtrees are computed once per block: fewer instructions than the outputs
  // compiled one by one
  CHECK(block_size * 10 < separate_size * 9);
}

TEST_CASE("ExprBlock computes a repeated subexpression once", "[expr][block]") {
  // Robertson's flows: K2·y2·y3 in the first two, K3·y2·y2 in the last two
  const Expr y1 = make_var(0, {}), y2 = make_var(1, {}), y3 = make_var(2, {});
  const Expr k2yy = make_op(Op::Mul, {make_const(1e4), y2, y3});
  const Expr k3yy = make_op(Op::Mul, {make_const(3e7), y2, y2});
  const Expr k1y = make_op(Op::Mul, {make_const(0.04), y1});
  const std::vector<Expr> flows = {
      make_op(Op::Add, {make_op(Op::Neg, {k1y}), k2yy}),
      make_op(Op::Add, {k1y, make_op(Op::Neg, {k2yy}), make_op(Op::Neg, {k3yy})}), k3yy};
  const ExprBlock block(flows);
  // k1y, k2yy (2), k3yy (2), then k2yy − k1y, k1y − k2yy − k3yy (a + (−b) is a − b): 8
  // operations, no loads
  CHECK(block.size() == 8);
  std::size_t postfix = 0;  // CompiledExpr: one program per flow, each loading its leaves
  for (const auto& f : flows) postfix += CompiledExpr(f).size();
  CHECK(postfix == 26);
  std::vector<double> out(3), regs(block.scratch_size());
  const std::vector<double> x{0.7, 2e-5, 0.3}, u;
  block.eval({x, u}, out, regs);
  CHECK(out[0] == -0.04 * 0.7 + 1e4 * 2e-5 * 0.3);
  CHECK(out[1] == 0.04 * 0.7 + -(1e4 * 2e-5 * 0.3) + -(3e7 * 2e-5 * 2e-5));
  CHECK(out[2] == 3e7 * 2e-5 * 2e-5);
  // the same tree twice is one program; a constant and a variable as outputs work
  const std::vector<Expr> twice = {k2yy, k2yy, make_const(-0.0), y3};
  const ExprBlock b2(twice);
  CHECK(b2.size() == 3);  // two multiplies and the constant
  std::vector<double> o2(4), r2(b2.scratch_size());
  b2.eval({x, u}, o2, r2);
  CHECK(o2[0] == o2[1]);
  CHECK(std::signbit(o2[2]));
  CHECK(o2[3] == 0.3);
}

TEST_CASE("ExprBlock checks its point and buffers and does not allocate", "[expr][block][alloc]") {
  test::ExprGen gen(11, {});
  std::vector<Expr> outs;
  outs.reserve(40);
  for (int i = 0; i < 40; ++i) outs.push_back(gen.any());
  const ExprBlock block(outs);
  std::vector<double> out(outs.size()), regs(block.scratch_size());
  const std::vector<double> x{0.3, -0.7, 1.1}, u{0.01, -0.02};
  const std::vector<double> short_x{0.3};
  CHECK_THROWS_AS(block.eval({short_x, u}, out, regs), std::invalid_argument);
  std::vector<double> short_regs(block.scratch_size() - 1);
  CHECK_THROWS_AS(block.eval({x, u}, out, short_regs), std::invalid_argument);
  std::vector<double> short_out(outs.size() - 1);
  CHECK_THROWS_AS(block.eval({x, u}, short_out, regs), std::invalid_argument);
  Expr bad;
  bad.op = Op::Add;
  bad.args = {make_const(1)};
  CHECK_THROWS_AS(ExprBlock(std::vector<Expr>{bad}), std::invalid_argument);

  const long before = mmca::test::thread_allocation_count();
  double sum = 0;
  for (int rep = 0; rep < 20; ++rep) {
    block.eval({x, u}, out, regs);
    sum += out[0];
  }
  CHECK(mmca::test::thread_allocation_count() - before == 0);
  volatile double sink = sum;
  (void)sink;
}
