// The top-level items other than PRIMITIVE and VERIFY: headers, imports, nodes, interfaces.
#include "parser_impl.hpp"

namespace mmca::dsl::detail {

void Parser::parse_interface_header(ast::File& f) {
  const std::uint32_t begin = advance().offset;  // INTERFACE
  advance();                                     // =
  ast::InterfaceHeader h;
  if (parse_ident(h.name, "the interface name")) {
    h.range = from(begin);
    f.interface_headers.push_back(h);
  }
  end_statement(Block::Top, "after 'INTERFACE = name'");
}
void Parser::parse_initnode_header(ast::File& f) {
  const std::uint32_t begin = advance().offset;  // INITNODE
  ast::InitNodeHeader h;
  if (expect(TK::Assign, "after 'INITNODE'") && parse_ident(h.name, "the initial node's name")) {
    h.range = from(begin);
    f.initnode_headers.push_back(h);
  }
  end_statement(Block::Top, "after 'INITNODE = name'");
}
void Parser::parse_import(ast::File& f) {
  const std::uint32_t begin = advance().offset;  // IMPORT
  if (!at(TK::String)) {
    error_here("expected the path of the file to import as a string, found " + describe(cur()));
    end_statement(Block::Top, "after the import");
    return;
  }
  const Token& t = advance();
  if (t.length < 2 || text(t).back() != '"') {  // unterminated: reported by the lexer
    end_statement(Block::Top, "after the import path");
    return;
  }
  ast::Import imp;
  imp.path = string_value(text(t));
  imp.path_range = range(t);
  imp.range = from(begin);
  f.imports.push_back(std::move(imp));
  end_statement(Block::Top, "after the import path");
}

// Handles the end of a block: END, or the start of another item / end of file (E0204).
// Returns true when the block loop must stop.
bool Parser::block_end(SourceRange opener, const char* what) {
  if (at(TK::KwEnd)) {
    advance();
    return true;
  }
  if (at(TK::Eof) || is_item_start(kind())) {
    panic_ = false;
    if (Diagnostic* d = error(
            DiagKind::UnterminatedBlock, here(),
            std::string("expected 'END' to close the ") + what + ", found " + describe(cur())))
      d->note(std::string("the ") + what + " begins here", opener);
    panic_ = false;
    return true;
  }
  return false;
}

ast::Node Parser::parse_node() {
  ast::Node n;
  const Token& b = advance();  // BEGIN
  n.begin_range = range(b);
  const int errors_before = diag_.error_count();
  while (!block_end(n.begin_range, "node")) {
    panic_ = false;
    const std::uint32_t begin = cur().offset;
    switch (kind()) {
      case TK::KwName:
      case TK::KwType: {
        const bool is_name = at(TK::KwName);
        advance();
        ast::NodeField field;
        if (expect(TK::Assign, is_name ? "after 'NAME'" : "after 'TYPE'") &&
            parse_ident(field.value, is_name ? "the node's name" : "the node's type")) {
          field.range = from(begin);
          (is_name ? names_ : types_).push_back(field);
        }
        end_statement(Block::Node, is_name ? "after the node's name" : "after the node's type");
        break;
      }
      case TK::KwTransition: {
        advance();
        ast::TransitionItem tr;
        if (expect(TK::LBracket, "after 'TRANSITION'") && parse_ident(tr.event, "an event name") &&
            expect(TK::RBracket, "after the event name") &&
            expect(TK::Assign, "after 'TRANSITION[event]'") &&
            parse_ident(tr.target, "the target node's name")) {
          tr.range = from(begin);
          transitions_.push_back(tr);
        }
        end_statement(Block::Node, "after the transition");
        break;
      }
      case TK::Identifier: {
        ast::ParamAssign p;
        parse_ident(p.name, "a parameter name");
        if (expect(TK::Assign, "after the parameter name")) {
          p.value = parse_value();
          p.range = from(begin);
          if (p.value.kind != ast::Value::Kind::Error) params_.push_back(std::move(p));
        }
        end_statement(Block::Node, "after the parameter value");
        break;
      }
      default:
        error_here("expected 'NAME', 'TYPE', 'TRANSITION', a parameter name or 'END', found " +
                   describe(cur()));
        advance();
        sync(Block::Node);
        break;
    }
  }
  // The items were collected in scratch vectors reused across nodes; each list is now
  // allocated once at its final size (a spec of 100,000 nodes makes this count).
  auto move_into = [](auto& scratch, auto& target) {
    target.assign(std::make_move_iterator(scratch.begin()), std::make_move_iterator(scratch.end()));
    scratch.clear();
  };
  move_into(names_, n.names);
  move_into(types_, n.types);
  move_into(transitions_, n.transitions);
  move_into(params_, n.params);
  n.range = from(n.begin_range.begin);
  n.syntax_error = diag_.error_count() != errors_before;
  return n;
}

ast::InterfaceDecl Parser::parse_interface_decl() {
  ast::InterfaceDecl d;
  const Token& b = advance();  // INTERFACE
  const SourceRange opener = range(b);
  parse_ident(d.name, "the interface name or '='");
  panic_ = false;
  while (!block_end(opener, "interface")) {
    panic_ = false;
    const std::uint32_t begin = cur().offset;
    if (!at(TK::KwChannel)) {
      error_here("expected 'CHANNEL' or 'END', found " + describe(cur()));
      advance();
      sync(Block::Interface);
      continue;
    }
    advance();
    ast::Channel c;
    bool ok = parse_ident(c.name, "the channel name") &&
              expect(TK::LBracket, "after the channel name") &&
              parse_integer(c.size, c.size_range, "channel size") &&
              expect(TK::RBracket, "after the channel size") &&
              expect(TK::Colon, "before the channel's units");
    if (ok) {
      if (at(TK::LBracket)) {
        advance();
        c.unit_list = true;
        for (;;) {
          c.units.push_back(parse_unit(false));
          if (!accept(TK::Comma)) break;
        }
        ok = expect(TK::RBracket, "to close the unit list");
      } else {
        c.units.push_back(parse_unit(false));
      }
    }
    ok = ok && expect(TK::KwRate, "after the channel's units") &&
         parse_quantity(c.rate, "the channel rate");
    if (ok) {
      c.range = from(begin);
      d.channels.push_back(std::move(c));
    }
    end_statement(Block::Interface, "after the channel");
  }
  d.range = from(opener.begin);
  return d;
}

}  // namespace mmca::dsl::detail
