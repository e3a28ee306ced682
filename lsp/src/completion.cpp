// Completion and document symbols. Completion reads the tokens before the cursor: after
// `TRANSITION[` the events of the node's type, after `TRANSITION[E] =` the nodes (and End),
// after `TYPE =` the primitive types, after `INITNODE =` the nodes, and at the start of a
// statement the keywords of the enclosing block (in a node also its type's parameters not yet
// set).
#include <set>

#include "internal.hpp"
#include "mmca/dsl/lexer.hpp"
#include "mmca/lsp/server.hpp"

namespace mmca::lsp::detail {

namespace ast = dsl::ast;
using dsl::TokenKind;
using nlohmann::json;

namespace {

// LSP CompletionItemKind and SymbolKind values.
constexpr int kItemClass = 7, kItemModule = 9, kItemProperty = 10, kItemKeyword = 14,
              kItemEvent = 23;
constexpr int kSymClass = 5, kSymProperty = 7, kSymInterface = 11, kSymVariable = 13,
              kSymObject = 19, kSymEvent = 24, kSymNamespace = 3;

json item(std::string_view label, int kind, const std::string& detail = "") {
  json j{{"label", std::string(label)}, {"kind", kind}};
  if (!detail.empty()) j["detail"] = detail;
  return j;
}

void keywords(std::initializer_list<const char*> words, json& out) {
  for (const char* w : words) out.push_back(item(w, kItemKeyword));
}

const ast::Primitive* primitive(const Analysis& a, std::string_view name) {
  for (const ast::File& f : a.files)
    for (const ast::Primitive& p : f.primitives)
      if (p.name.text == name) return &p;
  return nullptr;
}

void node_names(const Analysis& a, json& out, bool with_end) {
  for (const ast::Node& n : a.files[static_cast<std::size_t>(a.doc)].nodes)
    if (!n.names.empty())
      out.push_back(item(n.names[0].value.text, kItemModule,
                         n.types.empty() ? "" : std::string(n.types[0].value.text)));
  if (with_end) out.push_back(item("End", kItemModule, "the terminal node"));
}

// The node being edited at `offset`: the one whose range holds it, else the last one begun
// before it (a node without its END yet).
const ast::Node* node_around(const Analysis& a, std::uint32_t offset) {
  const ast::Node* last = nullptr;
  for (const ast::Node& n : a.files[static_cast<std::size_t>(a.doc)].nodes) {
    if (n.range.begin <= offset && offset <= n.range.end) return &n;
    if (n.range.begin <= offset) last = &n;
  }
  return last;
}

enum class Block { Top, Node, Primitive, Interface, Verify };

// The block the cursor is in, from the last block keyword before it that has no END yet.
Block block_of(const std::vector<dsl::Token>& toks, std::size_t count) {
  for (std::size_t i = count; i-- > 0;) {
    switch (toks[i].kind) {
      case TokenKind::KwEnd:
        return Block::Top;
      case TokenKind::KwBegin:
        return Block::Node;
      case TokenKind::KwPrimitive:
        return Block::Primitive;
      case TokenKind::KwVerify:
        return Block::Verify;
      case TokenKind::KwInterface:
        // INTERFACE X (a declaration) opens a block; INTERFACE = X; is a header.
        if (i + 1 < count && toks[i + 1].kind == TokenKind::Identifier) return Block::Interface;
        break;
      default:
        break;
    }
  }
  return Block::Top;
}

void statement_start(const Analysis& a, Block block, std::uint32_t offset, json& out) {
  switch (block) {
    case Block::Top:
      keywords({"INTERFACE", "INITNODE", "IMPORT", "BEGIN", "PRIMITIVE", "VERIFY"}, out);
      return;
    case Block::Primitive:
      keywords({"PARAM", "VAR", "INPUT", "ENTRY", "FLOW", "INVARIANT", "EVENT", "FAULT", "END"},
               out);
      return;
    case Block::Interface:
      keywords({"CHANNEL", "END"}, out);
      return;
    case Block::Verify:
      keywords({"INIT", "HORIZON", "SAFE", "REACH", "SWEEP", "END"}, out);
      return;
    case Block::Node:
      break;
  }
  keywords({"NAME", "TYPE", "TRANSITION", "END"}, out);
  const ast::Node* n = node_around(a, offset);
  if (!n || n->types.empty()) return;
  const ast::Primitive* p = primitive(a, n->types[0].value.text);
  if (!p) return;
  std::set<std::string_view> set;
  for (const ast::ParamAssign& pa : n->params) set.insert(pa.name.text);
  for (const ast::ParamDecl& d : p->params)
    if (!set.count(d.name.text))
      out.push_back(item(d.name.text, kItemProperty,
                         dsl::valid_utf8(a.result.sources.text(d.range_of_decl))));
}

}  // namespace

json completion(const Env& env, std::uint32_t offset) {
  const Analysis& a = env.a;
  dsl::DiagnosticEngine ignored;
  const dsl::TokenBuffer buf = dsl::lex(a.result.sources, a.doc, ignored);
  // The tokens wholly before the cursor; an identifier or keyword the cursor is in (or just
  // after) is the prefix being typed and is left out.
  std::size_t count = 0;
  while (count < buf.tokens.size() && buf.tokens[count].kind != TokenKind::Eof &&
         buf.tokens[count].end() <= offset)
    ++count;
  if (count > 0 && buf.tokens[count - 1].end() == offset &&
      (buf.tokens[count - 1].kind == TokenKind::Identifier ||
       dsl::is_keyword(buf.tokens[count - 1].kind)))
    --count;
  const auto kind = [&](std::size_t back) {
    return count >= back ? buf.tokens[count - back].kind : TokenKind::Eof;
  };
  json out = json::array();
  if (kind(1) == TokenKind::LBracket && kind(2) == TokenKind::KwTransition) {
    const ast::Node* n = node_around(a, offset);
    if (n && !n->types.empty())
      if (const ast::Primitive* p = primitive(a, n->types[0].value.text))
        for (const ast::EventDecl& e : p->events)
          out.push_back(item(e.name.text, kItemEvent, "event of " + std::string(p->name.text)));
  } else if (kind(1) == TokenKind::Assign && kind(2) == TokenKind::RBracket &&
             kind(4) == TokenKind::LBracket && kind(5) == TokenKind::KwTransition) {
    node_names(a, out, true);
  } else if (kind(1) == TokenKind::Assign && kind(2) == TokenKind::KwType) {
    for (const ast::File& f : a.files)
      for (const ast::Primitive& p : f.primitives)
        out.push_back(item(p.name.text, kItemClass, "PRIMITIVE"));
  } else if (kind(1) == TokenKind::Assign && kind(2) == TokenKind::KwInitnode) {
    node_names(a, out, false);
  } else if (kind(1) == TokenKind::Assign && kind(2) == TokenKind::KwInterface) {
    for (const ast::File& f : a.files)
      for (const ast::InterfaceDecl& d : f.interfaces)
        out.push_back(item(d.name.text, kItemClass, "INTERFACE"));
  } else if (count == 0 || kind(1) == TokenKind::Semicolon || kind(1) == TokenKind::KwBegin ||
             kind(1) == TokenKind::KwEnd ||
             (kind(2) == TokenKind::KwPrimitive && kind(1) == TokenKind::Identifier)) {
    statement_start(a, block_of(buf.tokens, count), offset, out);
  }
  return {{"isIncomplete", false}, {"items", out}};
}

json document_symbols(const Env& env) {
  const ast::File& file = env.a.files[static_cast<std::size_t>(env.a.doc)];
  json out = json::array();
  auto symbol = [&](std::string_view name, int kind, const dsl::SourceRange& range,
                    const dsl::SourceRange& selection, const std::string& detail = "") {
    json j{{"name", name.empty() ? std::string("(unnamed)") : std::string(name)},
           {"kind", kind},
           {"range", env.range(range)},
           {"selectionRange", env.range(selection)}};
    if (!detail.empty()) j["detail"] = detail;
    return j;
  };
  for (const ast::Node& n : file.nodes) {
    const dsl::SourceRange sel = n.names.empty() ? n.begin_range : n.names[0].value.range;
    json s = symbol(n.names.empty() ? "" : n.names[0].value.text, kSymObject, n.range, sel,
                    n.types.empty() ? "" : std::string(n.types[0].value.text));
    json children = json::array();
    for (const ast::TransitionItem& t : n.transitions)
      children.push_back(symbol(t.event.text, kSymEvent, t.range, t.event.range,
                                "-> " + std::string(t.target.text)));
    s["children"] = children;
    out.push_back(std::move(s));
  }
  for (const ast::Primitive& p : file.primitives) {
    json s = symbol(p.name.text, kSymClass, p.range, p.name.range, "PRIMITIVE");
    json children = json::array();
    for (const ast::ParamDecl& d : p.params)
      children.push_back(symbol(d.name.text, kSymProperty, d.range_of_decl, d.name.range, "PARAM"));
    for (const ast::VarDecl& v : p.vars)
      children.push_back(symbol(v.name.text, kSymVariable, v.decl_range, v.name.range, "VAR"));
    for (const ast::EventDecl& e : p.events)
      children.push_back(symbol(e.name.text, kSymEvent, e.range, e.name.range, "EVENT"));
    s["children"] = children;
    out.push_back(std::move(s));
  }
  for (const ast::InterfaceDecl& d : file.interfaces)
    out.push_back(symbol(d.name.text, kSymInterface, d.range, d.name.range, "INTERFACE"));
  for (const ast::Verify& v : file.verifies)
    out.push_back(
        symbol("VERIFY", kSymNamespace, v.range, {v.range.file, v.range.begin, v.range.begin + 6}));
  return out;
}

}  // namespace mmca::lsp::detail
