// Printing: exact spellings for hand-picked trees, and a round trip through an independent
// recursive-descent parser of the expression grammar (language draft, section 4) for thousands
// of random trees: whatever to_string prints must parse back to the same tree.
#include <catch2/catch.hpp>

#include <charconv>
#include <cstdlib>
#include <stdexcept>

#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {

const std::vector<std::string> kVars{"ex", "ey", "ez"};
const std::vector<std::string> kInputs{"w", "v"};
const std::vector<std::string> kNodes{"Grasp", "Pull"};
const ExprNames kNames{kVars, kInputs, kNodes};

Expr x(int i) {
  return make_var(i, Dim::length());
}
Expr c(double v) {
  return make_const(v);
}
Expr op(Op o, Expr a) {
  return make_op(o, {std::move(a)});
}
Expr op(Op o, Expr a, Expr b) {
  return make_op(o, {std::move(a), std::move(b)});
}

// Parser of the grammar:
//   expr = or ; or = and {"OR" and} ; and = not {"AND" not} ; not = ["NOT"] cmp ;
//   cmp = sum [cmpop sum] ; sum = prod {("+"|"-") prod} ; prod = unary {("*"|"/") unary} ;
//   unary = ["-"] power ; power = atom ["^" unary] ;
//   atom = number | ident | ident "(" expr {"," expr} ")" | "(" expr ")" | TRUE | FALSE
// A "-" directly before a number is folded into the number (the language's quantity rule).
class Parser {
 public:
  explicit Parser(std::string text) : s_(std::move(text)) {}
  Expr parse() {
    Expr e = or_();
    skip();
    if (p_ != s_.size()) throw std::runtime_error("trailing text at " + std::to_string(p_));
    return e;
  }

 private:
  void skip() {
    while (p_ < s_.size() && s_[p_] == ' ') ++p_;
  }
  bool eat(const std::string& t) {
    skip();
    if (s_.compare(p_, t.size(), t) != 0) return false;
    // keywords must not continue as identifiers; "<" must not be the start of "<="
    const char next = p_ + t.size() < s_.size() ? s_[p_ + t.size()] : '\0';
    if (std::isalpha(static_cast<unsigned char>(t[0])) &&
        std::isalnum(static_cast<unsigned char>(next)))
      return false;
    if ((t == "<" || t == ">") && next == '=') return false;
    p_ += t.size();
    return true;
  }
  Expr or_() {
    Expr e = and_();
    while (eat("OR")) e = op(Op::Or, std::move(e), and_());
    return e;
  }
  Expr and_() {
    Expr e = not_();
    while (eat("AND")) e = op(Op::And, std::move(e), not_());
    return e;
  }
  Expr not_() {
    if (eat("NOT")) return op(Op::Not, cmp());
    return cmp();
  }
  Expr cmp() {
    Expr e = sum();
    static const std::pair<const char*, Op> ops[] = {{"<=", Op::Le}, {">=", Op::Ge}, {"==", Op::Eq},
                                                     {"!=", Op::Ne}, {"<", Op::Lt},  {">", Op::Gt}};
    for (const auto& [t, o] : ops)
      if (eat(t)) return op(o, std::move(e), sum());
    return e;
  }
  Expr sum() {
    Expr e = prod();
    while (true) {
      if (eat("+"))
        e = op(Op::Add, std::move(e), prod());
      else if (eat("-"))
        e = op(Op::Sub, std::move(e), prod());
      else
        return e;
    }
  }
  Expr prod() {
    Expr e = unary();
    while (true) {
      if (eat("*"))
        e = op(Op::Mul, std::move(e), unary());
      else if (eat("/"))
        e = op(Op::Div, std::move(e), unary());
      else
        return e;
    }
  }
  Expr unary() {
    skip();
    if (p_ < s_.size() && s_[p_] == '-') {
      ++p_;
      skip();
      if (p_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[p_]))) {
        // -number is a negative quantity; it may still be the base of "^"
        Expr n = number(true);
        return power_tail(std::move(n));
      }
      return op(Op::Neg, power());
    }
    return power();
  }
  Expr power_tail(Expr base) {
    if (eat("^")) return op(Op::Pow, std::move(base), unary());
    return base;
  }
  Expr power() { return power_tail(atom()); }
  Expr number(bool negative) {
    double v = 0;
    const char* b = s_.data() + p_;
    auto [ptr, ec] = std::from_chars(b, s_.data() + s_.size(), v);
    if (ec != std::errc{}) throw std::runtime_error("bad number at " + std::to_string(p_));
    p_ += static_cast<std::size_t>(ptr - b);
    return c(negative ? -v : v);
  }
  Expr atom() {
    skip();
    if (eat("(")) {
      Expr e = or_();
      if (!eat(")")) throw std::runtime_error("expected ) at " + std::to_string(p_));
      return e;
    }
    if (p_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[p_]))) return number(false);
    std::size_t b = p_;
    while (p_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[p_])) || s_[p_] == '_'))
      ++p_;
    const std::string id = s_.substr(b, p_ - b);
    if (id.empty()) throw std::runtime_error("expected an atom at " + std::to_string(p_));
    if (id == "TRUE" || id == "FALSE") return make_bool(id == "TRUE");
    if (eat("(")) {
      auto o = op_from_name(id);
      if (!o) throw std::runtime_error("unknown function " + id);
      std::vector<Expr> args{or_()};
      while (eat(",")) args.push_back(or_());
      if (!eat(")")) throw std::runtime_error("expected ) after arguments");
      return make_op(*o, std::move(args));
    }
    for (std::size_t i = 0; i < kVars.size(); ++i)
      if (id == kVars[i]) return make_var(static_cast<int>(i), Dim::none());
    for (std::size_t i = 0; i < kInputs.size(); ++i)
      if (id == kInputs[i]) return make_input(static_cast<int>(i), Dim::none());
    throw std::runtime_error("unknown name " + id);
  }

  std::string s_;
  std::size_t p_ = 0;
};

// "-2" prints the same for Neg(2) and the constant -2, "a - b" for Sub(a, b) and +(a, neg(b)),
// "a + b + c" for +(+(a, b), c) and +(a, b, c): compare modulo that (a - b is a + -b and an n-ary
// node its left fold, bit for bit).
Expr fold_neg(const Expr& e) {
  Expr r = e;
  for (auto& a : r.args) a = fold_neg(a);
  if (r.op == Op::Neg && r.args[0].op == Op::Const && !r.args[0].boolean)
    return c(-r.args[0].value);
  if (r.op == Op::Sub) r = fold_neg(make_op(Op::Add, {r.args[0], op(Op::Neg, r.args[1])}));
  if (op_is_nary(r.op) && r.args[0].op == r.op) {
    std::vector<Expr> flat = r.args[0].args;
    flat.insert(flat.end(), r.args.begin() + 1, r.args.end());
    r.args = std::move(flat);
  }
  return r;
}

// Structural equality of op, value, index and arguments (dims, locs and flags are not printed).
bool same_tree_raw(const Expr& a, const Expr& b) {
  if (a.op != b.op || a.args.size() != b.args.size()) return false;
  if (a.op == Op::Const && !(a.value == b.value && std::signbit(a.value) == std::signbit(b.value)))
    return false;
  if ((a.op == Op::Var || a.op == Op::Input) && a.index != b.index) return false;
  for (std::size_t i = 0; i < a.args.size(); ++i)
    if (!same_tree_raw(a.args[i], b.args[i])) return false;
  return true;
}
bool same_tree(const Expr& a, const Expr& b) {
  return same_tree_raw(fold_neg(a), fold_neg(b));
}

}  // namespace

TEST_CASE("to_string prints the door sample guard", "[print]") {
  auto guard = [](int i) { return op(Op::Le, op(Op::Abs, x(i)), c(0.005)); };
  Expr e = op(Op::And, op(Op::And, guard(0), guard(1)), guard(2));
  CHECK(to_string(e, kNames) == "abs(ex) <= 0.005 AND abs(ey) <= 0.005 AND abs(ez) <= 0.005");
}

TEST_CASE("to_string puts parentheses exactly where the grammar needs them", "[print]") {
  CHECK(to_string(op(Op::Mul, op(Op::Add, x(0), x(1)), x(2)), kNames) == "(ex + ey) * ez");
  CHECK(to_string(op(Op::Add, x(0), op(Op::Mul, x(1), x(2))), kNames) == "ex + ey * ez");
  CHECK(to_string(op(Op::Sub, x(0), op(Op::Sub, x(1), x(2))), kNames) == "ex - (ey - ez)");
  CHECK(to_string(op(Op::Sub, op(Op::Sub, x(0), x(1)), x(2)), kNames) == "ex - ey - ez");
  CHECK(to_string(op(Op::Div, x(0), op(Op::Mul, x(1), x(2))), kNames) == "ex / (ey * ez)");
  CHECK(to_string(op(Op::Pow, x(0), op(Op::Pow, x(1), x(2))), kNames) == "ex^ey^ez");
  CHECK(to_string(op(Op::Pow, op(Op::Pow, x(0), x(1)), x(2)), kNames) == "(ex^ey)^ez");
  CHECK(to_string(op(Op::Neg, op(Op::Pow, x(0), c(2))), kNames) == "-ex^2");
  CHECK(to_string(op(Op::Pow, op(Op::Neg, x(0)), c(2)), kNames) == "(-ex)^2");
  CHECK(to_string(op(Op::Pow, c(-2), x(0)), kNames) == "(-2)^ex");
  CHECK(to_string(op(Op::Pow, x(0), c(-2)), kNames) == "ex^-2");
  CHECK(to_string(op(Op::Neg, op(Op::Neg, x(0))), kNames) == "-(-ex)");
  CHECK(to_string(op(Op::Neg, op(Op::Pow, c(2), x(0))), kNames) == "-(2^ex)");
  CHECK(to_string(op(Op::Mul, x(0), op(Op::Neg, x(1))), kNames) == "ex * -ey");
  CHECK(to_string(op(Op::Add, x(0), c(-0.5)), kNames) == "ex - 0.5");  // a - b is a + -b
  CHECK(to_string(op(Op::Not, op(Op::And, make_bool(true), make_bool(false))), kNames) ==
        "NOT (TRUE AND FALSE)");
  CHECK(to_string(op(Op::Or, op(Op::And, make_bool(true), make_bool(false)), make_bool(true)),
                  kNames) == "TRUE AND FALSE OR TRUE");
  CHECK(to_string(op(Op::And, make_bool(true), op(Op::Or, make_bool(false), make_bool(true))),
                  kNames) == "TRUE AND (FALSE OR TRUE)");
  CHECK(to_string(op(Op::Lt, op(Op::Lt, x(0), x(1)), c(1)), kNames) == "(ex < ey) < 1");
  CHECK(to_string(op(Op::Atan2, x(0), op(Op::Add, x(1), make_input(0, {}))), kNames) ==
        "atan2(ex, ey + w)");
  CHECK(to_string(op(Op::Mul, op(Op::Ge, x(0), c(0)), x(1)), kNames) == "(ex >= 0) * ey");
  Expr in_pull;
  in_pull.op = Op::InNode;
  in_pull.index = 1;
  in_pull.boolean = true;
  Expr in_end = in_pull;
  in_end.index = -1;
  CHECK(to_string(op(Op::Not, op(Op::And, in_pull, op(Op::Lt, x(2), c(1)))), kNames) ==
        "NOT (Pull AND ez < 1)");
  CHECK(to_string(in_end, kNames) == "End");
}

TEST_CASE("to_string prints numbers in shortest round-trip form and names out of range",
          "[print]") {
  CHECK(to_string(c(0.1), {}) == "0.1");
  CHECK(to_string(c(1e-10), {}) == "1e-10");
  CHECK(to_string(c(2), {}) == "2");
  CHECK(to_string(c(1.0 / 3.0), {}) == "0.3333333333333333");
  CHECK(to_string(x(7), kNames) == "x#7");
  CHECK(to_string(make_input(4, {}), {}) == "u#4");
}

TEST_CASE("to_string output parses back to the same tree (3000 random trees)", "[print]") {
  test::GenOptions opt;
  opt.num_vars = 3;
  opt.num_inputs = 2;
  test::ExprGen gen(20261214, opt);
  for (int i = 0; i < 3000; ++i) {
    const Expr e = gen.any();
    const std::string text = to_string(e, kNames);
    INFO(text);
    Expr back;
    REQUIRE_NOTHROW(back = Parser(text).parse());
    REQUIRE(same_tree(e, back));
  }
}
