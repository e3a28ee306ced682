// Interval evaluation: enclosures contain sampled point values (CompiledExpr), eval_truth agrees
// with sampling, and the basic operations are rounded outward exactly (checked in __float128).
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <numbers>

#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {

using Quad = __float128;  // 113-bit significand: sums and products of doubles are exact

using test::c;
using test::op;
using test::x;

Interval eval1(const Expr& e, Interval a) {
  return eval_interval(e, {std::span<const Interval>(&a, 1), {}});
}
Interval eval2(const Expr& e, Interval a, Interval b) {
  const Interval box[2] = {a, b};
  return eval_interval(e, {box, {}});
}

// Points of a box interval worth sampling: ends, middle, random interior points, and the
// special points of the operators (multiples of pi/2 for the trig functions, the domain edges
// -1, 0, 1) when they lie inside.
std::vector<double> sample_points(test::ExprGen& g, Interval iv) {
  std::vector<double> pts{iv.lo, iv.hi, iv.mid()};
  for (int i = 0; i < 6; ++i) pts.push_back(g.real(iv.lo, iv.hi));
  for (int k = -8; k <= 8; ++k) {
    const double s = k * std::numbers::pi / 2;
    for (double p : {s, std::nextafter(s, -1e9), std::nextafter(s, 1e9)})
      if (iv.contains(p)) pts.push_back(p);
  }
  for (double p : {-1.0, 0.0, 1.0, std::nextafter(1.0, 2.0), std::nextafter(-1.0, -2.0)})
    if (iv.contains(p)) pts.push_back(p);
  return pts;
}

Interval random_interval(test::ExprGen& g, double spread) {
  const double center = g.real(-spread, spread);
  const int kind = g.pick(0, 5);
  double r = 0;
  if (kind == 1) r = 1e-9;
  if (kind == 2) r = g.real(0, 0.1);
  if (kind >= 3) r = g.real(0, 2);
  // around trig extrema and domain edges
  if (g.pick(0, 7) == 0)
    return {std::numbers::pi / 2 - g.real(0, 0.01), std::numbers::pi / 2 + g.real(0, 0.01)};
  if (g.pick(0, 7) == 0) return {1.0 - g.real(0, 0.01), 1.0 + g.real(0, 0.01)};
  if (g.pick(0, 9) == 0) return {0.0, g.real(0, 1)};
  return {center - r, center + r};
}

}  // namespace

TEST_CASE("interval enclosures contain every sampled value of random expressions", "[interval]") {
  test::GenOptions opt;
  opt.max_depth = 5;
  test::ExprGen g(8128, opt);
  long checked = 0;
  long truth_checked = 0;
  int decided = 0;
  for (int i = 0; i < 3000; ++i) {
    const Expr e = g.any();
    const CompiledExpr ce(e);
    std::vector<Interval> bx(3), bu(2);
    for (auto& iv : bx) iv = random_interval(g, 3);
    for (auto& iv : bu) iv = random_interval(g, 1);
    const IntervalBox box{bx, bu};
    const Interval enc = eval_interval(e, box);
    const Truth truth = eval_truth(e, box);
    if (truth != Truth::Unknown) ++decided;
    std::vector<std::vector<double>> px, pu;
    for (auto& iv : bx) px.push_back(sample_points(g, iv));
    for (auto& iv : bu) pu.push_back(sample_points(g, iv));
    for (int s = 0; s < 40; ++s) {
      std::vector<double> xs(3), us(2);
      for (std::size_t k = 0; k < 3; ++k)
        xs[k] = px[k][static_cast<std::size_t>(g.pick(0, static_cast<int>(px[k].size()) - 1))];
      for (std::size_t k = 0; k < 2; ++k)
        us[k] = pu[k][static_cast<std::size_t>(g.pick(0, static_cast<int>(pu[k].size()) - 1))];
      const double v = ce.eval({xs, us});
      const bool holds = v != 0.0;
      const bool truth_ok = truth == Truth::Unknown || holds == (truth == Truth::True);
      ++truth_checked;
      // undefined (NaN) points are not part of the enclosure (documented)
      const bool enclosed = std::isnan(v) || enc.contains(v);
      if (!std::isnan(v)) ++checked;
      if (!truth_ok || !enclosed) {  // the message is built only on failure
        INFO(to_string(e, {}) << "\n  value " << v << " at x = (" << xs[0] << ", " << xs[1] << ", "
                              << xs[2] << "), u = (" << us[0] << ", " << us[1] << ")\n  enclosure ["
                              << enc.lo << ", " << enc.hi << "], truth "
                              << static_cast<int>(truth));
        REQUIRE(truth_ok);
        REQUIRE(enclosed);
      }
    }
  }
  CHECK(checked > 60000);
  CHECK(truth_checked == 3000 * 40);
  CHECK(decided > 300);  // the three-valued result is informative, not always Unknown
}

TEST_CASE("trig enclosures: extrema inside the interval, tight between them", "[interval]") {
  const double pi = std::numbers::pi;
  const Expr s = op(Op::Sin, {x(0)});
  const Expr co = op(Op::Cos, {x(0)});
  Interval r = eval1(s, {1.5, 1.6});  // contains pi/2
  CHECK(r.hi == 1.0);
  CHECK(r.lo <= std::sin(1.5));
  CHECK(r.lo >= std::sin(1.5) - 1e-15);
  r = eval1(s, {0.1, 0.2});  // monotone part: the enclosure is the end values, widened a few ulps
  CHECK(r.lo <= std::sin(0.1));
  CHECK(r.hi >= std::sin(0.2));
  CHECK(r.width() <= std::sin(0.2) - std::sin(0.1) + 1e-15);
  r = eval1(co, {3.0, 3.3});  // contains pi
  CHECK(r.lo == -1.0);
  r = eval1(co, {-0.1, 0.1});  // contains 0
  CHECK(r.hi == 1.0);
  r = eval1(s, {100 * pi - 0.5 * pi - 1e-3, 100 * pi - 0.5 * pi + 1e-3});  // a minimum far out
  CHECK(r.lo == -1.0);
  r = eval1(s, {-10, 10});
  CHECK(r.lo == -1.0);
  CHECK(r.hi == 1.0);
  r = eval1(op(Op::Tan, {x(0)}), {1.5, 1.6});  // pole at pi/2
  CHECK(r.lo == -INFINITY);
  CHECK(r.hi == INFINITY);
  r = eval1(op(Op::Tan, {x(0)}), {-0.5, 0.5});
  CHECK(r.lo <= std::tan(-0.5));
  CHECK(r.hi >= std::tan(0.5));
  CHECK(r.hi < std::tan(0.5) + 1e-14);
}

TEST_CASE("domains: partly outside is clipped, entirely outside is empty", "[interval]") {
  Interval r = eval1(op(Op::Sqrt, {x(0)}), {-1, 4});
  CHECK(r.lo == 0.0);
  CHECK(r.hi == 2.0);  // sqrt(4) is exact, so is its upward rounding
  CHECK(eval1(op(Op::Sqrt, {x(0)}), {-3, -1}).empty());
  r = eval1(op(Op::Log, {x(0)}), {-1, 1});
  CHECK(r.lo == -INFINITY);
  CHECK(r.hi >= 0.0);
  CHECK(r.hi < 1e-15);
  r = eval1(op(Op::Asin, {x(0)}), {0.5, 3});
  CHECK(r.hi >= std::asin(1.0));
  CHECK(r.lo <= std::asin(0.5));
  CHECK(eval1(op(Op::Acos, {x(0)}), {1.5, 3}).empty());
  // predicates over a partly undefined expression: NaN compares false, so not True
  const Interval box[1] = {{-1, 4}};
  CHECK(eval_truth(op(Op::Le, {op(Op::Sqrt, {x(0)}), c(10)}), {box, {}}) == Truth::Unknown);
  const Interval pos[1] = {{1, 4}};
  CHECK(eval_truth(op(Op::Le, {op(Op::Sqrt, {x(0)}), c(10)}), {pos, {}}) == Truth::True);
  const Interval neg[1] = {{-4, -1}};
  CHECK(eval_truth(op(Op::Le, {op(Op::Sqrt, {x(0)}), c(10)}), {neg, {}}) == Truth::False);
  CHECK(eval_truth(op(Op::Ne, {op(Op::Sqrt, {x(0)}), c(10)}), {neg, {}}) == Truth::True);
  // division by an interval containing zero
  r = eval2(op(Op::Div, {x(0), x(1)}), {1, 2}, {-1, 1});
  CHECK(r.lo == -INFINITY);
  CHECK(r.hi == INFINITY);
}

TEST_CASE("pow with integer and real exponents", "[interval]") {
  Interval r = eval1(op(Op::Pow, {x(0), c(2)}), {-2, 3});
  CHECK(r.lo == 0.0);
  CHECK(r.hi >= 9.0);
  CHECK(r.hi < 9.0 + 1e-13);
  r = eval1(op(Op::Pow, {x(0), c(3)}), {-2, -1});
  CHECK(r.lo <= -8.0);
  CHECK(r.hi >= -1.0);
  CHECK(r.hi < -1.0 + 1e-14);
  r = eval1(op(Op::Pow, {x(0), c(-1)}), {-1, 1});
  CHECK(r.lo == -INFINITY);
  CHECK(r.hi == INFINITY);
  r = eval1(op(Op::Pow, {x(0), c(-2)}), {-2, 1});
  CHECK(r.lo <= 0.25);
  CHECK(r.hi == INFINITY);
  r = eval1(op(Op::Pow, {x(0), c(0.5)}), {-1, 4});  // negative bases give NaN: clipped
  CHECK(r.lo == 0.0);
  CHECK(r.hi >= 2.0);
  r = eval2(op(Op::Pow, {x(0), x(1)}), {0.5, 2}, {-1, 1});
  CHECK(r.lo <= 0.5);
  CHECK(r.hi >= 2.0);
  // a negative base with an exponent interval that holds integers: (-2)^{1,2,3}
  r = eval2(op(Op::Pow, {x(0), x(1)}), {-2, -2}, {0.5, 3.5});
  CHECK(r.lo <= -8.0);
  CHECK(r.hi >= 4.0);
  CHECK(eval1(op(Op::Pow, {x(0), c(0)}), {-5, 5}).lo == 1.0);
}

TEST_CASE("+ - * / and sqrt are rounded outward exactly", "[interval]") {
  test::ExprGen g(1234, {});
  // |m| in [1/8, 1) and exponents in [-25, 25]: the exact sum of two such doubles spans at most
  // 53 + 54 bits, so __float128 (113 bits) holds sums and products exactly
  auto rnd = [&] {
    const double m = g.real(0.125, 1) * (g.pick(0, 1) ? 1 : -1);
    return std::ldexp(m, g.pick(-25, 25));
  };
  const Op ops[] = {Op::Add, Op::Sub, Op::Mul, Op::Div};
  for (int i = 0; i < 20000; ++i) {
    const double a = rnd(), b = rnd();
    const Op o = ops[i % 4];
    const Interval r = eval2(op(o, {x(0), x(1)}), {a, a}, {b, b});
    Quad exact = 0;
    switch (o) {
      case Op::Add:
        exact = Quad(a) + Quad(b);
        break;
      case Op::Sub:
        exact = Quad(a) - Quad(b);
        break;
      case Op::Mul:
        exact = Quad(a) * Quad(b);
        break;
      default:
        exact = Quad(a) / Quad(b);  // rounded to 113 bits: far finer than a double ulp
        break;
    }
    INFO(op_name(o) << " " << a << " " << b);
    REQUIRE(Quad(r.lo) <= exact);
    REQUIRE(exact <= Quad(r.hi));
    // tight: a single double, or two neighbours
    REQUIRE((r.lo == r.hi || std::nextafter(r.lo, INFINITY) == r.hi));
    if (Quad(double(exact)) == exact && o != Op::Div) REQUIRE(r.lo == r.hi);
  }
  for (int i = 0; i < 5000; ++i) {
    const double a = std::fabs(rnd());
    const Interval r = eval1(op(Op::Sqrt, {x(0)}), {a, a});
    REQUIRE(Quad(r.lo) * Quad(r.lo) <= Quad(a));
    REQUIRE(Quad(r.hi) * Quad(r.hi) >= Quad(a));
    REQUIRE((r.lo == r.hi || std::nextafter(r.lo, INFINITY) == r.hi));
  }
  // 0.1 + 0.2 is not a double: the enclosure is the two doubles around it
  const Interval r = eval2(op(Op::Add, {x(0), x(1)}), {0.1, 0.1}, {0.2, 0.2});
  CHECK(r.lo < r.hi);
  CHECK(Quad(r.lo) <= Quad(0.1) + Quad(0.2));
  CHECK(Quad(r.hi) >= Quad(0.1) + Quad(0.2));
  // exact operations stay points
  const Interval six = eval2(op(Op::Div, {x(0), x(1)}), {12, 12}, {2, 2});
  CHECK(six.lo == 6.0);
  CHECK(six.hi == 6.0);
}

TEST_CASE("eval_truth of the door sample guard", "[interval]") {
  auto g1 = [](int i) { return op(Op::Le, {op(Op::Abs, {x(i)}), c(0.005)}); };
  const Expr guard = op(Op::And, {op(Op::And, {g1(0), g1(1)}), g1(2)});
  const Interval inside[3] = {{-0.004, 0.004}, {-0.001, 0.005}, {0, 0}};
  const Interval outside[3] = {{0.01, 0.3}, {-0.001, 0.001}, {0, 0}};
  const Interval straddle[3] = {{-0.004, 0.004}, {0.004, 0.006}, {0, 0}};
  CHECK(eval_truth(guard, {inside, {}}) == Truth::True);
  CHECK(eval_truth(guard, {outside, {}}) == Truth::False);
  CHECK(eval_truth(guard, {straddle, {}}) == Truth::Unknown);
  CHECK(eval_truth(op(Op::Not, {guard}), {inside, {}}) == Truth::False);
  CHECK(eval_truth(op(Op::Or, {guard, make_bool(true)}), {straddle, {}}) == Truth::True);
  Expr in_node;
  in_node.op = Op::InNode;
  in_node.index = 2;
  in_node.boolean = true;
  CHECK(eval_truth(in_node, {{}, {}, 2}) == Truth::True);
  CHECK(eval_truth(in_node, {{}, {}, 1}) == Truth::False);
}

TEST_CASE("eval_interval checks its box", "[interval]") {
  const Interval bad[1] = {{1, 0}};
  CHECK_THROWS_AS(eval_interval(x(0), {bad, {}}), std::invalid_argument);
  const Interval nan[1] = {{NAN, 1}};
  CHECK_THROWS_AS(eval_interval(x(0), {nan, {}}), std::invalid_argument);
  const Interval one[1] = {{0, 1}};
  CHECK_THROWS_AS(eval_interval(x(1), {one, {}}), std::invalid_argument);
  CHECK_THROWS_AS(eval_interval(make_input(0, {}), {one, {}}), std::invalid_argument);
}
