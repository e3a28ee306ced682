// The parser's class, shared by its source files (internal to mmca::dsl): parser.cpp (token
// access, errors, the file loop, values and units), parser_expr.cpp (expressions),
// parser_items.cpp (headers, imports, nodes, interfaces), parser_primitive.cpp (PRIMITIVE
// blocks) and parser_verify.cpp (VERIFY blocks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/dsl/ast.hpp"
#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/lexer.hpp"
#include "mmca/dsl/token.hpp"
#include "mmca/ir/limits.hpp"

namespace mmca::dsl::detail {

using TK = TokenKind;
inline constexpr int kMaxDepth = ir::kMaxExprDepth;  // one limit: parser, compiler, IR reader

// Which block a statement belongs to: decides where error recovery stops.
enum class Block { Top, Node, Interface, Primitive, Verify };

bool is_item_start(TK k);
bool is_statement_start(Block b, TK k);

class Parser {
 public:
  // Tokens come from a buffer lexed before, or straight from a lexer (no buffer at all).
  Parser(const TokenBuffer& tokens, DiagnosticEngine& diagnostics)
      : file_(tokens.file), text_(tokens.text), buffer_(&tokens.tokens), diag_(diagnostics) {}
  Parser(Lexer& lexer, DiagnosticEngine& diagnostics)
      : file_(lexer.file()), text_(lexer.text()), lexer_(&lexer), diag_(diagnostics) {}

  ast::File parse_file();
  ast::Expr parse_single_expression();

 private:
  // ---- token access (parser.cpp) --------------------------------------------------------------
  // A ring of lookahead tokens (the grammar needs two), filled from the source on demand.
  // References returned by tok()/cur() stay valid until the next advance().
  Token pull() const {
    if (lexer_) return lexer_->next();
    const auto& b = *buffer_;
    if (next_ < b.size()) return b[next_++];
    const auto n = static_cast<std::uint32_t>(text_.size());
    return b.empty() ? Token{TK::Eof, n, 0} : b.back();  // a buffer always ends with Eof
  }
  const Token& tok(std::size_t k) const {
    while (count_ <= k) {
      ring_[(head_ + count_) % kRing] = pull();
      ++count_;
    }
    return ring_[(head_ + k) % kRing];
  }
  const Token& cur() const { return tok(0); }
  TK kind(std::size_t k = 0) const { return tok(k).kind; }
  bool at(TK k) const { return cur().kind == k; }
  Token advance() {
    const Token t = cur();
    if (t.kind != TK::Eof) {
      prev_end_ = t.end();
      head_ = (head_ + 1) % kRing;
      --count_;
      ++consumed_;
    }
    return t;
  }
  bool accept(TK k) {
    if (!at(k)) return false;
    advance();
    return true;
  }
  SourceRange range(const Token& t) const { return {file_, t.offset, t.end()}; }
  SourceRange from(std::uint32_t begin) const { return {file_, begin, prev_end_}; }
  std::string_view text(const Token& t) const { return text_.substr(t.offset, t.length); }
  std::string describe(const Token& t) const;

  // ---- errors (parser.cpp) --------------------------------------------------------------------
  Diagnostic* error(DiagKind k, SourceRange where, std::string message);
  SourceRange here() const;
  void error_here(std::string message);
  bool expect(TK k, const char* context);
  bool newline_before_current() const;
  void end_statement(Block block, const char* context);
  void sync(Block block);

  // ---- pieces (parser.cpp) --------------------------------------------------------------------
  bool parse_ident(ast::Ident& out, const char* what);
  bool number_value(const Token& t, double& value, bool& is_integer);
  bool parse_integer(std::int64_t& out, SourceRange& where, const char* what);
  bool unit_follows() const;
  bool unit_factor_follows(std::size_t k) const;
  ast::Unit parse_unit(bool after_number);
  bool parse_quantity(ast::Quantity& q, const char* what);
  bool parse_range(ast::Range& r, const char* what);
  ast::Value parse_value(int depth = 0);

  // ---- expressions (parser_expr.cpp) ----------------------------------------------------------
  struct ChainGuard;
  ast::Expr make_error(std::uint32_t begin);
  ast::Expr make_binary(ast::BinaryOp op, ast::Expr lhs, ast::Expr rhs);
  ast::Expr make_unary(ast::UnaryOp op, ast::Expr arg, std::uint32_t begin);
  bool chain_level(ChainGuard& chain);
  template <class ToOp, class Operand>
  ast::Expr parse_chain(ast::Expr first, ToOp to_op, Operand operand);
  bool too_deep();
  ast::Expr parse_expr() { return parse_or(); }
  ast::Expr parse_or();
  ast::Expr parse_and();
  ast::Expr parse_not();
  ast::Expr parse_cmp();
  ast::Expr parse_sum();
  ast::Expr parse_prod();
  ast::Expr parse_unary();
  ast::Expr parse_power();
  ast::Expr parse_atom();

  // ---- items (parser_items.cpp) ---------------------------------------------------------------
  void parse_interface_header(ast::File& f);
  void parse_initnode_header(ast::File& f);
  void parse_import(ast::File& f);
  bool block_end(SourceRange opener, const char* what);
  ast::Node parse_node();
  ast::InterfaceDecl parse_interface_decl();

  // ---- PRIMITIVE (parser_primitive.cpp) -------------------------------------------------------
  ast::Primitive parse_primitive();
  void parse_param_decl(ast::Primitive& p, std::uint32_t begin);
  void parse_var_decl(ast::Primitive& p, std::uint32_t begin);
  void parse_input_decl(ast::Primitive& p, std::uint32_t begin);
  void parse_entry_decl(ast::Primitive& p, std::uint32_t begin);
  void parse_flow_decl(ast::Primitive& p, std::uint32_t begin);
  void parse_invariant_decl(ast::Primitive& p, std::uint32_t begin);
  void parse_event_decl(ast::Primitive& p, std::uint32_t begin);

  // ---- VERIFY (parser_verify.cpp) -------------------------------------------------------------
  ast::Verify parse_verify();
  void parse_init_item(ast::Verify& v, std::uint32_t begin);
  void parse_horizon_item(ast::Verify& v, std::uint32_t begin);
  void parse_safe_item(ast::Verify& v, std::uint32_t begin);
  void parse_reach_item(ast::Verify& v, std::uint32_t begin);
  void parse_sweep_item(ast::Verify& v, std::uint32_t begin);

  static constexpr std::size_t kRing = 4;
  FileId file_;
  std::string_view text_;
  Lexer* lexer_ = nullptr;
  const std::vector<Token>* buffer_ = nullptr;
  mutable std::size_t next_ = 0;  // next token of buffer_
  mutable Token ring_[kRing];
  mutable std::size_t head_ = 0, count_ = 0;
  std::size_t consumed_ = 0;  // tokens consumed: the top-level loop checks it makes progress
  DiagnosticEngine& diag_;
  std::uint32_t prev_end_ = 0;
  bool panic_ = false;
  int depth_ = 0;
  std::vector<ast::NodeField> names_, types_;
  std::vector<ast::TransitionItem> transitions_;
  std::vector<ast::ParamAssign> params_;
};

}  // namespace mmca::dsl::detail
