#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "mmca/dsl/lexer.hpp"
#include "mmca/dsl/parser.hpp"

using namespace mmca::dsl;

namespace {
struct Parsed {
  SourceManager sm;
  DiagnosticEngine diag;
  ast::File file;
  std::string_view text(SourceRange r) const { return sm.text(r); }
  std::vector<std::string> codes() const {
    std::vector<std::string> c;
    for (const auto& d : diag.diagnostics()) c.push_back(d.code);
    return c;
  }
};

std::unique_ptr<Parsed> parse_text(const std::string& text) {
  auto p = std::make_unique<Parsed>();
  const FileId f = p->sm.add_buffer("p.mmca", text);
  p->file = parse_file(p->sm, f, p->diag);
  return p;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kDoor = std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door.mmca";
}  // namespace

TEST_CASE("the paper's door sample parses: headers, three nodes, values, transitions", "[parser]") {
  auto p = parse_text(read(kDoor));
  CHECK(p->diag.diagnostics().empty());
  const auto& f = p->file;
  REQUIRE(f.interface_headers.size() == 1);
  CHECK(f.interface_headers[0].name.text == "Puma560_XR4000");
  REQUIRE(f.initnode_headers.size() == 1);
  CHECK(f.initnode_headers[0].name.text == "Approach");
  REQUIRE(f.nodes.size() == 3);
  const auto& pull = f.nodes[2];
  CHECK(pull.names[0].value.text == "Pull");
  CHECK(pull.types[0].value.text == "Follow_Arc");
  REQUIRE(pull.params.size() == 2);
  CHECK(pull.params[1].name.text == "Angle");
  CHECK(pull.params[1].value.kind == ast::Value::Kind::Quantity);
  CHECK(pull.params[1].value.quantity.value == 90.0);
  CHECK_FALSE(pull.params[1].value.quantity.unit);
  REQUIRE(pull.transitions.size() == 1);
  CHECK(pull.transitions[0].event.text == "Ready");
  CHECK(pull.transitions[0].target.text == "End");
  CHECK(f.nodes[0].params[0].value.kind == ast::Value::Kind::Ident);
  CHECK(f.nodes[0].params[0].value.ident.text == "Door_Handle");
  // Every node carries its source range: BEGIN ... END.
  CHECK(p->text(pull.range).substr(0, 5) == "BEGIN");
  CHECK(p->text(pull.range).substr(p->text(pull.range).size() - 3) == "END");
  CHECK(p->text(pull.transitions[0].range) == "TRANSITION[Ready] = End");
}

TEST_CASE("CRLF line ends, tabs and a missing final newline change nothing", "[parser]") {
  std::string text = read(kDoor);
  std::string crlf;
  for (char c : text) {
    if (c == '\n')
      crlf += "\r\n";
    else if (c == ' ')
      crlf += '\t';
    else
      crlf += c;
  }
  while (!crlf.empty() && (crlf.back() == '\n' || crlf.back() == '\r')) crlf.pop_back();
  auto p = parse_text(crlf);
  CHECK(p->diag.diagnostics().empty());
  CHECK(p->file.nodes.size() == 3);
  CHECK(p->file.nodes[2].transitions[0].target.text == "End");
}

TEST_CASE("headers in any order", "[parser]") {
  auto p = parse_text("BEGIN NAME = A; TYPE = T; END INITNODE = A; INTERFACE = I;");
  CHECK(p->diag.diagnostics().empty());
  CHECK(p->file.nodes.size() == 1);
  CHECK(p->file.initnode_headers.size() == 1);
  CHECK(p->file.interface_headers.size() == 1);
}

TEST_CASE("INTERFACE declaration with channels and unit lists", "[parser]") {
  auto p = parse_text(
      "INTERFACE Puma\n  CHANNEL arm[6] : rad RATE 100 Hz;\n"
      "  CHANNEL platform[3] : [m, m, rad] RATE 10 Hz;\nEND\n");
  CHECK(p->diag.diagnostics().empty());
  REQUIRE(p->file.interfaces.size() == 1);
  const auto& i = p->file.interfaces[0];
  REQUIRE(i.channels.size() == 2);
  CHECK(i.channels[0].size == 6);
  CHECK_FALSE(i.channels[0].unit_list);
  CHECK(i.channels[1].unit_list);
  REQUIRE(i.channels[1].units.size() == 3);
  CHECK(i.channels[1].units[2].factors[0].name == "rad");
  CHECK(i.channels[1].rate.value == 10.0);
  CHECK(i.channels[1].rate.unit->factors[0].name == "Hz");
}

TEST_CASE("units: 1/s, rad/s, m/s, kg*m^2, m/s^2 and 2 1/s", "[parser]") {
  auto p = parse_text(
      "PRIMITIVE P\n"
      "  PARAM a : 1/s = 2 1/s;\n"
      "  PARAM b : rad/s = 0.5 rad/s;\n"
      "  PARAM c : m/s IN [-0.1 m/s, 0.1 m/s];\n"
      "  PARAM d : kg*m^2 = 3 kg*m^2;\n"
      "  PARAM e : m/s^2;\n"
      "  VAR g : 1 IN [0, 1];\n"
      "END\n");
  REQUIRE(p->diag.diagnostics().empty());
  const auto& prm = p->file.primitives[0].params;
  REQUIRE(prm.size() == 5);
  auto factors = [](const ast::Unit& u) {
    std::vector<std::pair<std::string, int>> f;
    for (const auto& x : u.factors) f.emplace_back(std::string(x.name), x.exponent);
    return f;
  };
  using F = std::vector<std::pair<std::string, int>>;
  CHECK(factors(prm[0].type.unit) == F{{"s", -1}});
  CHECK(factors(prm[0].default_value->quantity.unit.value()) == F{{"s", -1}});
  CHECK(prm[0].default_value->quantity.value == 2.0);
  CHECK(factors(prm[1].type.unit) == F{{"rad", 1}, {"s", -1}});
  CHECK(prm[2].range->lo.value == -0.1);
  CHECK(factors(*prm[2].range->hi.unit) == F{{"m", 1}, {"s", -1}});
  CHECK(factors(prm[3].type.unit) == F{{"kg", 1}, {"m", 2}});
  CHECK(factors(prm[4].type.unit) == F{{"m", 1}, {"s", -2}});
  CHECK(factors(p->file.primitives[0].vars[0].unit).empty());  // the unit 1
}

TEST_CASE("PRIMITIVE with every item", "[parser]") {
  auto p = parse_text(
      "PRIMITIVE Follow_Arc\n"
      "  PARAM Radius : m IN [0.1, 3] = 0.8;\n"
      "  PARAM Mode : SYMBOL;  PARAM N : INT = 3;  PARAM On : BOOL = TRUE;\n"
      "  VAR phi : rad;\n"
      "  INPUT w : m/s IN [-0.002, 0.002];\n"
      "  ENTRY phi = 0;\n"
      "  FLOW phi' = 0.5 rad/s;\n"
      "  INVARIANT phi <= 90 deg;\n"
      "  EVENT Ready WHEN phi >= pi/2 AND NOT (phi > 2);\n"
      "  EVENT Lost;\n"
      "END\n");
  REQUIRE(p->diag.diagnostics().empty());
  const auto& prim = p->file.primitives[0];
  CHECK(prim.params.size() == 4);
  CHECK(prim.params[1].type.kind == ast::ParamType::Kind::Symbol);
  CHECK(prim.params[2].type.kind == ast::ParamType::Kind::Int);
  CHECK(prim.params[3].default_value->kind == ast::Value::Kind::Bool);
  CHECK(prim.vars.size() == 1);
  CHECK(prim.inputs.size() == 1);
  CHECK(prim.entries.size() == 1);
  REQUIRE(prim.flows.size() == 1);
  CHECK(prim.flows[0].var.text == "phi");
  CHECK(prim.flows[0].rhs.kind == ast::Expr::Kind::Number);
  CHECK(prim.flows[0].rhs.number.value == 0.5);
  CHECK(prim.invariants.size() == 1);
  REQUIRE(prim.events.size() == 2);
  CHECK(prim.events[0].when);
  CHECK_FALSE(prim.events[1].when);
  CHECK(prim.events[0].when->binary == ast::BinaryOp::And);
}

TEST_CASE("expression precedence and associativity", "[parser]") {
  auto expr = [](const std::string& s) {
    auto p = std::make_unique<Parsed>();
    const FileId f = p->sm.add_buffer("e", s);
    const TokenBuffer tb = lex(p->sm, f, p->diag);
    ast::Expr e = parse_expression(tb, p->diag);
    REQUIRE(p->diag.diagnostics().empty());
    // Print fully parenthesized.
    std::function<std::string(const ast::Expr&)> show = [&](const ast::Expr& x) -> std::string {
      switch (x.kind) {
        case ast::Expr::Kind::Number:
          return std::string(p->sm.text(x.range));
        case ast::Expr::Kind::Name:
          return std::string(x.name.text);
        case ast::Expr::Kind::Bool:
          return x.boolean ? "TRUE" : "FALSE";
        case ast::Expr::Kind::Call: {
          std::string r = std::string(x.name.text) + "(";
          for (std::size_t i = 0; i < x.args.size(); ++i) r += (i ? "," : "") + show(x.args[i]);
          return r + ")";
        }
        case ast::Expr::Kind::Unary:
          return std::string(x.unary == ast::UnaryOp::Neg ? "(-" : "(NOT ") + show(x.args[0]) + ")";
        case ast::Expr::Kind::Binary: {  // a chain is one node: shown as its left fold
          REQUIRE(x.ops.size() + 1 == x.args.size());
          std::string r = show(x.args[0]);
          for (std::size_t i = 1; i < x.args.size(); ++i) {
            r.insert(0, "(");
            r.append(" ").append(ast::op_spelling(x.ops[i - 1])).append(" ");
            r.append(show(x.args[i])).append(")");
          }
          return r;
        }
        default:
          return "<error>";
      }
    };
    return show(e);
  };
  CHECK(expr("a + b * c") == "(a + (b * c))");
  CHECK(expr("a - b - c") == "((a - b) - c)");
  CHECK(expr("a / b * c") == "((a / b) * c)");
  CHECK(expr("-a^2") == "(-(a ^ 2))");
  CHECK(expr("a^b^c") == "(a ^ (b ^ c))");
  CHECK(expr("a^-b") == "(a ^ (-b))");
  CHECK(expr("a < b AND c >= d OR NOT e == f") == "(((a < b) AND (c >= d)) OR (NOT (e == f)))");
  CHECK(expr("-Gain*ex + w") == "(((-Gain) * ex) + w)");
  CHECK(expr("atan2(y, x) + abs(-z)") == "(atan2(y,x) + abs((-z)))");
  CHECK(expr("2 m * x") == "(2 m * x)");
  CHECK(expr("0.5 rad/s * t") == "(0.5 rad/s * t)");
  CHECK(expr("x / 2 s") == "(x / 2 s)");
  CHECK(expr("(a + b) * c") == "((a + b) * c)");
}

TEST_CASE("VERIFY block with every item", "[parser]") {
  auto p = parse_text(
      "VERIFY\n"
      "  INIT ex IN [-0.3, 0.3];  INIT g = 0;\n"
      "  HORIZON = 30 s;\n"
      "  SAFE \"never pull before the grip\": NOT (Pull AND g < 1);\n"
      "  SAFE g <= 1;\n"
      "  REACH End WITHIN 30 s;\n"
      "  SWEEP Pull.Speed IN [0.2 rad/s, 1 rad/s] STEPS 9;\n"
      "  SWEEP ex IN [0, 1] STEPS 3;\n"
      "END\n");
  REQUIRE(p->diag.diagnostics().empty());
  const auto& v = p->file.verifies.at(0);
  CHECK(v.inits.size() == 2);
  CHECK(v.inits[0].range);
  CHECK(v.inits[1].value);
  CHECK(v.horizons.at(0).value.value == 30.0);
  REQUIRE(v.safes.size() == 2);
  CHECK(*v.safes[0].label == "never pull before the grip");
  CHECK_FALSE(v.safes[1].label);
  CHECK(v.reaches.at(0).node.text == "End");
  REQUIRE(v.sweeps.size() == 2);
  CHECK(v.sweeps[0].first.text == "Pull");
  CHECK(v.sweeps[0].second->text == "Speed");
  CHECK(v.sweeps[0].steps == 9);
  CHECK_FALSE(v.sweeps[1].second);
}

TEST_CASE("IMPORT and list values", "[parser]") {
  auto p = parse_text("IMPORT \"lib/a.mmca\";\nBEGIN NAME = A; TYPE = T; Q = [1, 2 deg, -3]; END");
  REQUIRE(p->diag.diagnostics().empty());
  CHECK(p->file.imports.at(0).path == "lib/a.mmca");
  const auto& v = p->file.nodes[0].params[0].value;
  REQUIRE(v.kind == ast::Value::Kind::List);
  REQUIRE(v.list.size() == 3);
  CHECK(v.list[2].quantity.value == -3.0);
  CHECK(v.list[1].quantity.unit->factors[0].name == "deg");
}

TEST_CASE("error recovery: one run reports every independent error", "[parser]") {
  auto p = parse_text(
      "INTERFACE = X\n"  // missing ';' at a line end: taken as written
      "BEGIN\n"
      "  NAME Approach;\n"  // missing '='
      "  TYPE = T;\n"
      "  TRANSITION[E = B;\n"  // missing ']'
      "END\n"
      "BEGIN NAME = B; TYPE = ; END\n"  // missing type name
      "PRIMITIVE P FLOW x' = (1 + ; EVENT E; END\n");
  CHECK(p->codes() == std::vector<std::string>{"E0201", "E0201", "E0201", "E0201", "E0201"});
  // The parser kept going: both nodes, the primitive and its event are there.
  CHECK(p->file.interface_headers.size() == 1);
  CHECK(p->file.nodes.size() == 2);
  CHECK(p->file.nodes[0].types.size() == 1);
  CHECK(p->file.nodes[0].syntax_error);
  REQUIRE(p->file.primitives.size() == 1);
  CHECK(p->file.primitives[0].events.size() == 1);
  CHECK(p->file.primitives[0].syntax_error);
}

TEST_CASE("missing END is reported with a note at the block's start", "[parser]") {
  auto p = parse_text("BEGIN NAME = A; TYPE = T;\nBEGIN NAME = B; TYPE = T; END\n");
  REQUIRE(p->codes() == std::vector<std::string>{"E0204"});
  const auto& d = p->diag.diagnostics()[0];
  REQUIRE(d.notes.size() == 1);
  CHECK(d.notes[0].range.begin == 0);
  CHECK(p->file.nodes.size() == 2);
}

TEST_CASE("deep nesting is an error, not a stack overflow", "[parser]") {
  auto p = parse_text("PRIMITIVE P INVARIANT " + std::string(100000, '(') + "x" +
                      std::string(100000, ')') + "; END\n" + "PRIMITIVE Q INVARIANT " +
                      std::string(100000, '-') + "x > 0; INVARIANT 2" +
                      [] {
                        std::string s;
                        for (int i = 0; i < 100000; ++i) s += "^2";
                        return s;
                      }() +
                      " > 0; END\n");
  CHECK(p->codes() == std::vector<std::string>{"E0205", "E0205", "E0205"});
  CHECK(p->file.primitives.size() == 2);
}

TEST_CASE("a chain is one node one level deep however long", "[parser]") {
  std::string sum = "x", conj = "x > 0", quot = "x";
  for (int i = 1; i < 100000; ++i) sum += i % 3 ? " + x" : " - x";
  for (int i = 1; i < 50000; ++i) conj += " AND x > 0";
  for (int i = 1; i < 300; ++i) quot += " / x";
  auto p = parse_text("PRIMITIVE P INVARIANT " + sum + " > 0; INVARIANT " + conj + "; END\n" +
                      "PRIMITIVE Q INVARIANT " + quot + " > 0; END\n");
  // each / is one more level: 300 of them are E0205; the sum and the conjunction are fine
  CHECK(p->codes() == std::vector<std::string>{"E0205"});
  REQUIRE(p->file.primitives.size() == 2);
  const auto& inv = p->file.primitives[0].invariants;
  REQUIRE(inv.size() == 2);
  const ast::Expr& s = inv[0].predicate.args.at(0);
  CHECK(s.kind == ast::Expr::Kind::Binary);
  CHECK(s.args.size() == 100000);
  REQUIRE(s.ops.size() == 99999);
  CHECK(s.ops[2] == ast::BinaryOp::Sub);  // before the operand i = 3
  CHECK(s.ops[0] == ast::BinaryOp::Add);
  CHECK(inv[1].predicate.args.size() == 50000);
  CHECK(inv[1].predicate.binary == ast::BinaryOp::And);
}

TEST_CASE("parsing from the lexer directly equals parsing a token buffer", "[parser]") {
  // parse_file streams tokens from the lexer; parse() reads a buffer: same tree, same errors.
  const std::string text = read(kDoor) + "\nPRIMITIVE P VAR x : m; FLOW x' = -2 1/s * x + ; END\n";
  SourceManager sm;
  const FileId f = sm.add_buffer("s.mmca", text);
  DiagnosticEngine d1, d2;
  const ast::File a = parse_file(sm, f, d1);
  const TokenBuffer tb = lex(sm, f, d2);
  const ast::File b = parse(tb, d2);
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    CHECK(a.nodes[i].range == b.nodes[i].range);
    CHECK(a.nodes[i].params.size() == b.nodes[i].params.size());
    CHECK(a.nodes[i].transitions.size() == b.nodes[i].transitions.size());
  }
  REQUIRE(d1.diagnostics().size() == d2.diagnostics().size());
  for (std::size_t i = 0; i < d1.diagnostics().size(); ++i) {
    CHECK(d1.diagnostics()[i].code == d2.diagnostics()[i].code);
    CHECK(d1.diagnostics()[i].range == d2.diagnostics()[i].range);
  }
  CHECK(d1.diagnostics().size() == 1);
}
