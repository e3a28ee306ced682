// VERIFY blocks: one function per item kind (INIT, HORIZON, SAFE, REACH, SWEEP). Each takes the
// item from its keyword to its ';' and appends it only when it parsed without error.
#include "parser_impl.hpp"

namespace mmca::dsl::detail {

ast::Verify Parser::parse_verify() {
  ast::Verify v;
  const Token& b = advance();  // VERIFY
  const SourceRange opener = range(b);
  while (!block_end(opener, "VERIFY block")) {
    panic_ = false;
    const std::uint32_t begin = cur().offset;
    switch (kind()) {
      case TK::KwInit:
        parse_init_item(v, begin);
        break;
      case TK::KwHorizon:
        parse_horizon_item(v, begin);
        break;
      case TK::KwSafe:
        parse_safe_item(v, begin);
        break;
      case TK::KwReach:
        parse_reach_item(v, begin);
        break;
      case TK::KwSweep:
        parse_sweep_item(v, begin);
        break;
      default:
        error_here("expected 'INIT', 'HORIZON', 'SAFE', 'REACH', 'SWEEP' or 'END', found " +
                   describe(cur()));
        advance();
        sync(Block::Verify);
        break;
    }
  }
  v.range = from(opener.begin);
  return v;
}

// INIT x = quantity;  or  INIT x IN range;
void Parser::parse_init_item(ast::Verify& v, std::uint32_t begin) {
  advance();
  ast::InitItem it;
  bool ok = parse_ident(it.var, "the variable name");
  if (ok && accept(TK::Assign)) {
    it.value.emplace();
    ok = parse_quantity(*it.value, "the initial value");
  } else if (ok && accept(TK::KwIn)) {
    it.range.emplace();
    ok = parse_range(*it.range, "after 'IN'");
  } else if (ok) {
    error_here("expected '=' or 'IN' after the INIT variable, found " + describe(cur()));
    ok = false;
  }
  if (ok) {
    it.item_range = from(begin);
    v.inits.push_back(std::move(it));
  }
  end_statement(Block::Verify, "after the INIT item");
}

// HORIZON = quantity;
void Parser::parse_horizon_item(ast::Verify& v, std::uint32_t begin) {
  advance();
  ast::HorizonItem h;
  if (expect(TK::Assign, "after 'HORIZON'") && parse_quantity(h.value, "the horizon")) {
    h.range = from(begin);
    v.horizons.push_back(std::move(h));
  }
  end_statement(Block::Verify, "after the horizon");
}

// SAFE ["label":] predicate;
void Parser::parse_safe_item(ast::Verify& v, std::uint32_t begin) {
  advance();
  ast::SafeItem s;
  bool ok = true;
  if (at(TK::String)) {
    s.label = string_value(text(advance()));
    ok = expect(TK::Colon, "after the property label");
  }
  if (ok) {
    s.predicate = parse_expr();
    s.range = from(begin);
    if (!panic_) v.safes.push_back(std::move(s));
  }
  end_statement(Block::Verify, "after the SAFE property");
}

// REACH node WITHIN quantity;
void Parser::parse_reach_item(ast::Verify& v, std::uint32_t begin) {
  advance();
  ast::ReachItem r;
  if (parse_ident(r.node, "the node to reach") && expect(TK::KwWithin, "after the node to reach") &&
      parse_quantity(r.within, "the time bound")) {
    r.range = from(begin);
    v.reaches.push_back(std::move(r));
  }
  end_statement(Block::Verify, "after the REACH property");
}

// SWEEP x IN range STEPS n;  or  SWEEP Node.Param IN range STEPS n;
void Parser::parse_sweep_item(ast::Verify& v, std::uint32_t begin) {
  advance();
  ast::SweepItem s;
  bool ok = parse_ident(s.first, "a variable or Node.Param");
  if (ok && accept(TK::Dot)) {
    s.second.emplace();
    ok = parse_ident(*s.second, "the parameter name after '.'");
  }
  ok = ok && expect(TK::KwIn, "after the sweep target") && parse_range(s.range, "after 'IN'") &&
       expect(TK::KwSteps, "after the range") &&
       parse_integer(s.steps, s.steps_range, "the number of steps");
  if (ok) {
    s.item_range = from(begin);
    v.sweeps.push_back(std::move(s));
  }
  end_statement(Block::Verify, "after the SWEEP axis");
}

}  // namespace mmca::dsl::detail
