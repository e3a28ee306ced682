// PRIMITIVE blocks: one function per statement kind (PARAM, VAR, INPUT, ENTRY, FLOW, INVARIANT,
// EVENT/FAULT EVENT). Each takes the statement from its keyword to its ';' and appends what it
// parsed to the primitive only when the statement parsed without error.
#include "parser_impl.hpp"

namespace mmca::dsl::detail {

ast::Primitive Parser::parse_primitive() {
  ast::Primitive p;
  const Token& b = advance();  // PRIMITIVE
  const SourceRange opener = range(b);
  const int errors_before = diag_.error_count();
  parse_ident(p.name, "the primitive's name");
  panic_ = false;
  while (!block_end(opener, "primitive")) {
    panic_ = false;
    const std::uint32_t begin = cur().offset;
    switch (kind()) {
      case TK::KwParam:
        parse_param_decl(p, begin);
        break;
      case TK::KwVar:
        parse_var_decl(p, begin);
        break;
      case TK::KwInput:
        parse_input_decl(p, begin);
        break;
      case TK::KwEntry:
        parse_entry_decl(p, begin);
        break;
      case TK::KwFlow:
        parse_flow_decl(p, begin);
        break;
      case TK::KwInvariant:
        parse_invariant_decl(p, begin);
        break;
      case TK::KwFault:
      case TK::KwEvent:
        parse_event_decl(p, begin);
        break;
      default:
        error_here(
            "expected 'PARAM', 'VAR', 'INPUT', 'ENTRY', 'FLOW', 'INVARIANT', 'EVENT', 'FAULT' or "
            "'END', "
            "found " +
            describe(cur()));
        advance();
        sync(Block::Primitive);
        break;
    }
  }
  p.range = from(opener.begin);
  p.syntax_error = diag_.error_count() != errors_before;
  return p;
}

// PARAM name : (SYMBOL | INT | BOOL | unit) [IN range] [= value];
void Parser::parse_param_decl(ast::Primitive& p, std::uint32_t begin) {
  advance();
  ast::ParamDecl d;
  bool ok =
      parse_ident(d.name, "the parameter name") && expect(TK::Colon, "after the parameter name");
  if (ok) {
    const std::uint32_t tb = cur().offset;
    if (accept(TK::KwSymbol))
      d.type.kind = ast::ParamType::Kind::Symbol;
    else if (accept(TK::KwInt))
      d.type.kind = ast::ParamType::Kind::Int;
    else if (accept(TK::KwBool))
      d.type.kind = ast::ParamType::Kind::Bool;
    else
      d.type.unit = parse_unit(false);
    d.type.range = from(tb);
    ok = !panic_;
  }
  if (ok && at(TK::KwIn)) {
    advance();
    d.range.emplace();
    ok = parse_range(*d.range, "after 'IN'");
  }
  if (ok && at(TK::Assign)) {
    advance();
    d.default_value = parse_value();
    ok = d.default_value->kind != ast::Value::Kind::Error;
  }
  if (ok) {
    d.range_of_decl = from(begin);
    p.params.push_back(std::move(d));
  }
  end_statement(Block::Primitive, "after the parameter declaration");
}

// VAR name : unit [IN range];
void Parser::parse_var_decl(ast::Primitive& p, std::uint32_t begin) {
  advance();
  ast::VarDecl d;
  bool ok =
      parse_ident(d.name, "the variable name") && expect(TK::Colon, "after the variable name");
  if (ok) {
    d.unit = parse_unit(false);
    ok = !panic_;
  }
  if (ok && at(TK::KwIn)) {
    advance();
    d.range.emplace();
    ok = parse_range(*d.range, "after 'IN'");
  }
  if (ok) {
    d.decl_range = from(begin);
    p.vars.push_back(std::move(d));
  }
  end_statement(Block::Primitive, "after the variable declaration");
}

// INPUT name : unit IN range;  (an input needs its bounds)
void Parser::parse_input_decl(ast::Primitive& p, std::uint32_t begin) {
  advance();
  ast::InputDecl d;
  bool ok = parse_ident(d.name, "the input name") && expect(TK::Colon, "after the input name");
  if (ok) {
    d.unit = parse_unit(false);
    ok = !panic_;
  }
  ok = ok && expect(TK::KwIn, "after the input's unit (an input needs its bounds)") &&
       parse_range(d.range, "after 'IN'");
  if (ok) {
    d.decl_range = from(begin);
    p.inputs.push_back(std::move(d));
  }
  end_statement(Block::Primitive, "after the input declaration");
}

// ENTRY x = expr;  or  ENTRY x IN [lo, hi];
void Parser::parse_entry_decl(ast::Primitive& p, std::uint32_t begin) {
  advance();
  ast::EntryDecl d;
  const bool named = parse_ident(d.var, "the variable to reset");
  if (named && at(TK::KwIn)) {
    advance();  // ENTRY x IN [lo, hi]: the bounds are expressions (of the pre-state)
    if (expect(TK::LBracket, "after 'IN' (write ENTRY x IN [lo, hi])")) {
      d.value = parse_expr();
      if (!panic_ && expect(TK::Comma, "between the bounds of the ENTRY range")) {
        d.hi = parse_expr();
        if (!panic_ && expect(TK::RBracket, "to close the ENTRY range")) {
          d.range = from(begin);
          p.entries.push_back(std::move(d));
        }
      }
    }
  } else if (named && expect(TK::Assign, "after the ENTRY variable (or IN [lo, hi])")) {
    d.value = parse_expr();
    d.range = from(begin);
    if (!panic_) p.entries.push_back(std::move(d));
  }
  end_statement(Block::Primitive, "after the ENTRY reset");
}

// FLOW x' = expr;
void Parser::parse_flow_decl(ast::Primitive& p, std::uint32_t begin) {
  advance();
  ast::FlowDecl d;
  if (parse_ident(d.var, "the variable of the flow") &&
      expect(TK::Prime, "after the flow variable (write x' = ...)") &&
      expect(TK::Assign, "after x'")) {
    d.rhs = parse_expr();
    d.range = from(begin);
    if (!panic_) p.flows.push_back(std::move(d));
  }
  end_statement(Block::Primitive, "after the flow");
}

// INVARIANT predicate;
void Parser::parse_invariant_decl(ast::Primitive& p, std::uint32_t begin) {
  advance();
  ast::InvariantDecl d;
  d.predicate = parse_expr();
  d.range = from(begin);
  if (!panic_) p.invariants.push_back(std::move(d));
  end_statement(Block::Primitive, "after the invariant");
}

// [FAULT] EVENT name [WHEN predicate];
void Parser::parse_event_decl(ast::Primitive& p, std::uint32_t begin) {
  ast::EventDecl d;
  d.fault = at(TK::KwFault);
  advance();
  bool ok = !d.fault || expect(TK::KwEvent, "after 'FAULT' (write FAULT EVENT name)");
  ok = ok && parse_ident(d.name, "the event name");
  if (ok && at(TK::KwWhen)) {
    advance();
    d.when = parse_expr();
    ok = !panic_;
  }
  if (ok) {
    d.range = from(begin);
    p.events.push_back(std::move(d));
  }
  end_statement(Block::Primitive, "after the event");
}

}  // namespace mmca::dsl::detail
