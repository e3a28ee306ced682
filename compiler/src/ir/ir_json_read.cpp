// JSON reader of the IR (docs/ir.md documents every key); the writer is ir_json.cpp.
//
// The reader is strict: every required key must be present with the right type, unknown keys are
// rejected, every index must point at something that exists, and every error names the JSON
// pointer (RFC 6901) of the offending value. The writer refuses non-finite numbers (JSON has no
// NaN or infinity), so that everything it writes the reader accepts.
#include "mmca/ir/ir_json.hpp"

#include "json_pointer.hpp"
#include "json_reader.hpp"

#include "mmca/ir/limits.hpp"
#include "mmca/ir/output_file.hpp"
#include "mmca/ir/validate.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace mmca::ir {

using nlohmann::json;

namespace {

using namespace json_detail;

// ---- reader ---------------------------------------------------------------------------------

const std::string kEndName = "End";

// `depth` is the level of `j` (the root is level 1, as expr_depth counts).
Expr read_expr(const json& j, const std::string& ptr, const ExprContext& ctx, int depth) {
  if (depth > kMaxExprDepth)
    fail(ptr, "expression nested deeper than " + std::to_string(kMaxExprDepth) + " levels");
  Obj o(j, ptr, {"op", "value", "index", "name", "dim", "boolean", "loc", "args"});
  Expr e;
  const auto name = o.get<std::string>("op");
  auto op = op_from_name(name);
  if (!op) fail(o.at("op"), "unknown operator '" + name + "'");
  e.op = *op;
  const int arity = op_arity(e.op);
  if (e.op == Op::Const)
    e.value = o.get<double>("value");
  else if (const json* v = o.opt("value"))
    e.value = get_double(*v, o.at("value"));
  const bool indexed = e.op == Op::Var || e.op == Op::Input || e.op == Op::InNode;
  if (indexed)
    e.index = o.get<int>("index");
  else if (const json* v = o.opt("index"))
    e.index = get_int(*v, o.at("index"));
  const json* jname = o.opt("name");
  if (jname && !indexed) fail(o.at("name"), "only var, input and in_node leaves carry a name");
  switch (e.op) {
    case Op::Var: {
      const std::size_t n = ctx.variables ? ctx.variables->size() : SIZE_MAX;
      check_index(e.index, 0, n, o.at("index"), "variable");
      if (ctx.variables) check_name(jname, o.at("name"), (*ctx.variables)[std::size_t(e.index)]);
      if (!ctx.variables && jname) get_string(*jname, o.at("name"));
      break;
    }
    case Op::Input: {
      if (ctx.check_inputs && !ctx.inputs)
        fail(o.at("op"), "an input cannot appear here (inputs belong to a node)");
      const std::size_t n = ctx.inputs ? ctx.inputs->size() : SIZE_MAX;
      check_index(e.index, 0, n, o.at("index"), "input");
      if (ctx.inputs) check_name(jname, o.at("name"), (*ctx.inputs)[std::size_t(e.index)]);
      if (!ctx.inputs && jname) get_string(*jname, o.at("name"));
      break;
    }
    case Op::InNode: {
      const std::size_t n = ctx.nodes ? ctx.nodes->size() : SIZE_MAX;
      check_index(e.index, -1, n, o.at("index"), "node");
      if (ctx.nodes)
        check_name(jname, o.at("name"),
                   e.index == kEndNode ? kEndName : (*ctx.nodes)[std::size_t(e.index)]);
      if (!ctx.nodes && jname) get_string(*jname, o.at("name"));
      break;
    }
    default:
      break;
  }
  if (const json* d = o.opt("dim")) e.dim = get_dim(*d, o.at("dim"));
  if (const json* b = o.opt("boolean")) e.boolean = get_bool(*b, o.at("boolean"));
  e.loc = o.loc("loc", ctx);
  const json* args = o.opt("args");
  if (arity > 0 && !args) fail(ptr, "missing required key 'args' of operator '" + name + "'");
  if (args) {
    const std::string aptr = o.at("args");
    get_array(*args, aptr);
    if (!arity_fits(e.op, args->size()))
      fail(aptr, "operator '" + name + "' takes " + (op_is_nary(e.op) ? "at least " : "") +
                     std::to_string(arity) + " argument" + (arity == 1 ? "" : "s") + ", found " +
                     std::to_string(args->size()));
    e.args.reserve(args->size());
    for (std::size_t i = 0; i < args->size(); ++i)
      e.args.push_back(read_expr((*args)[i], child(aptr, i), ctx, depth + 1));
  }
  return e;
}

template <class F>
void for_each(const Obj& o, const char* key, F f) {
  const json& a = get_array(o.req(key), o.at(key));
  for (std::size_t i = 0; i < a.size(); ++i) f(a[i], child(o.at(key), i));
}

// The names a document's indices refer to (checked where a readability name is given).
struct Names {
  const std::vector<std::string>& variables;
  const std::vector<std::string>& nodes;
};

Interface read_interface(const Obj& top, const ExprContext& ctx) {
  Interface iface;
  Obj o(top.req("interface"), top.at("interface"), {"name", "channels", "loc"});
  iface.name = o.get<std::string>("name");
  for_each(o, "channels", [&](const json& j, const std::string& ptr) {
    Obj c(j, ptr, {"name", "size", "units", "rate_hz", "loc"});
    Channel ch;
    ch.name = c.get<std::string>("name");
    ch.size = c.get<int>("size");
    for_each(c, "units",
             [&](const json& u, const std::string& uptr) { ch.units.push_back(get_dim(u, uptr)); });
    ch.rate_hz = c.get<double>("rate_hz");
    ch.loc = c.loc("loc", ctx);
    iface.channels.push_back(std::move(ch));
  });
  iface.loc = o.loc("loc", ctx);
  return iface;
}

PrimitiveType read_type(const json& j, const std::string& ptr, const ExprContext& ctx) {
  Obj o(j, ptr, {"name", "params", "events", "fault_events", "has_model", "loc"});
  PrimitiveType t;
  t.name = o.get<std::string>("name");
  for_each(o, "params", [&](const json& jd, const std::string& dptr) {
    Obj d(jd, dptr, {"name", "kind", "dim", "range", "has_default", "loc"});
    ParamDecl pd;
    pd.name = d.get<std::string>("name");
    pd.kind = d.get<ParamKind>("kind");
    pd.dim = d.get<Dim>("dim");
    pd.range = d.get<std::optional<Range>>("range");
    pd.has_default = d.get<bool>("has_default");
    pd.loc = d.loc("loc", ctx);
    t.params.push_back(std::move(pd));
  });
  for_each(o, "events", [&](const json& je, const std::string& eptr) {
    t.events.push_back(get_string(je, eptr));
  });
  if (o.opt("fault_events"))
    for_each(o, "fault_events", [&](const json& je, const std::string& eptr) {
      t.fault_events.push_back(get_string(je, eptr));
    });
  t.has_model = o.get<bool>("has_model");
  t.loc = o.loc("loc", ctx);
  return t;
}

Variable read_variable(const json& j, const std::string& ptr, const ExprContext& ctx) {
  Obj o(j, ptr, {"name", "dim", "range", "loc", "builtin"});
  Variable v;
  v.name = o.get<std::string>("name");
  v.dim = o.get<Dim>("dim");
  v.range = o.get<std::optional<Range>>("range");
  v.loc = o.loc("loc", ctx);
  if (const json* b = o.opt("builtin")) v.builtin = get_bool(*b, o.at("builtin"));
  return v;
}

// A node's parameter values and inputs (the inputs' names go to `input_names`).
void read_node_params(const Obj& o, const ExprContext& ctx, Node& n,
                      std::vector<std::string>& input_names) {
  for_each(o, "params", [&](const json& jv, const std::string& vptr) {
    Obj v(jv, vptr, {"name", "kind", "number", "numbers", "symbol", "dim", "is_default", "loc"});
    ParamValue pv;
    pv.name = v.get<std::string>("name");
    pv.kind = v.get<ParamKind>("kind");
    pv.number = v.get<double>("number");
    for_each(v, "numbers", [&](const json& x, const std::string& xptr) {
      pv.numbers.push_back(get_double(x, xptr));
    });
    pv.symbol = v.get<std::string>("symbol");
    pv.dim = v.get<Dim>("dim");
    pv.is_default = v.get<bool>("is_default");
    pv.loc = v.loc("loc", ctx);
    n.params.push_back(std::move(pv));
  });
  for_each(o, "inputs", [&](const json& ji, const std::string& iptr) {
    Obj i(ji, iptr, {"name", "dim", "range", "loc"});
    Input in;
    in.name = i.get<std::string>("name");
    in.dim = i.get<Dim>("dim");
    in.range = i.get<Range>("range");
    in.loc = i.loc("loc", ctx);
    input_names.push_back(in.name);
    n.inputs.push_back(std::move(in));
  });
}

// A node's flows, entry resets, invariant, events and transitions (inputs already read).
void read_node_dynamics(const Obj& o, const Program& p, const ExprContext& ctx, const Names& names,
                        const std::vector<std::string>& input_names, Node& n) {
  const std::vector<std::string>& var_names = names.variables;
  const std::vector<std::string>& node_names = names.nodes;
  const std::size_t num_nodes = node_names.size();
  ExprContext nctx = ctx;
  nctx.inputs = &input_names;
  auto var_ref = [&](const Obj& r, int& var) {
    var = r.get<int>("var");
    check_index(var, 0, p.variables.size(), r.at("var"), "variable");
    check_name(r.opt("var_name"), r.at("var_name"), var_names[std::size_t(var)]);
  };
  for_each(o, "flows", [&](const json& jf, const std::string& fptr) {
    Obj f(jf, fptr, {"var", "var_name", "rhs", "loc"});
    Flow fl;
    var_ref(f, fl.var);
    fl.rhs = read_expr(f.req("rhs"), f.at("rhs"), nctx, 1);
    fl.loc = f.loc("loc", ctx);
    n.flows.push_back(std::move(fl));
  });
  // `value` (x := value) or `lo` and `hi` (x in [lo, hi]); never both forms in one reset
  for_each(o, "entry", [&](const json& jr, const std::string& rptr) {
    const bool ranged = jr.is_object() && (jr.contains("lo") || jr.contains("hi"));
    if (ranged) {
      Obj r(jr, rptr, {"var", "var_name", "lo", "hi", "loc"});
      RangeReset rs;
      var_ref(r, rs.var);
      rs.lo = read_expr(r.req("lo"), r.at("lo"), nctx, 1);
      rs.hi = read_expr(r.req("hi"), r.at("hi"), nctx, 1);
      rs.loc = r.loc("loc", ctx);
      n.entry_ranges.push_back(std::move(rs));
      return;
    }
    Obj r(jr, rptr, {"var", "var_name", "value", "loc"});
    Reset rs;
    var_ref(r, rs.var);
    rs.value = read_expr(r.req("value"), r.at("value"), nctx, 1);
    rs.loc = r.loc("loc", ctx);
    n.entry.push_back(std::move(rs));
  });
  const json& inv = o.req("invariant");
  if (!inv.is_null()) n.invariant = read_expr(inv, o.at("invariant"), nctx, 1);
  for_each(o, "events", [&](const json& je, const std::string& eptr) {
    Obj e(je, eptr, {"name", "guard", "fault", "loc"});
    Event ev;
    ev.name = e.get<std::string>("name");
    const json& g = e.req("guard");
    if (!g.is_null()) ev.guard = read_expr(g, e.at("guard"), nctx, 1);
    if (const json* f = e.opt("fault")) ev.fault = get_bool(*f, e.at("fault"));
    ev.loc = e.loc("loc", ctx);
    n.events.push_back(std::move(ev));
  });
  for_each(o, "transitions", [&](const json& jt, const std::string& tptr) {
    Obj t(jt, tptr, {"event", "event_name", "target", "target_name", "loc"});
    Transition tr;
    tr.event = t.get<int>("event");
    check_index(tr.event, 0, n.events.size(), t.at("event"), "event");
    check_name(t.opt("event_name"), t.at("event_name"), n.events[std::size_t(tr.event)].name);
    tr.target = t.get<int>("target");
    check_index(tr.target, kEndNode, num_nodes, t.at("target"), "node");
    check_name(t.opt("target_name"), t.at("target_name"),
               tr.target == kEndNode ? kEndName : node_names[std::size_t(tr.target)]);
    tr.loc = t.loc("loc", ctx);
    n.transitions.push_back(tr);
  });
}

Node read_node(const json& j, const std::string& ptr, const Program& p, const ExprContext& ctx,
               const Names& names) {
  Obj o(j, ptr,
        {"name", "type", "type_index", "params", "inputs", "flows", "entry", "invariant", "events",
         "transitions", "loc", "name_loc"});
  Node n;
  n.name = o.get<std::string>("name");
  n.type = o.get<std::string>("type");
  n.type_index = o.get<int>("type_index");
  check_index(n.type_index, -1, p.types.size(), o.at("type_index"), "type");
  if (n.type_index >= 0 && p.types[std::size_t(n.type_index)].name != n.type)
    fail(o.at("type"), "type '" + n.type + "' does not match type_index " +
                           std::to_string(n.type_index) + ", which is '" +
                           p.types[std::size_t(n.type_index)].name + "'");
  std::vector<std::string> input_names;
  read_node_params(o, ctx, n, input_names);
  read_node_dynamics(o, p, ctx, names, input_names, n);
  n.loc = o.loc("loc", ctx);
  n.name_loc = o.loc("name_loc", ctx);
  return n;
}

SweepAxis read_sweep(const json& js, const std::string& sptr, const ExprContext& ctx,
                     const Names& names, std::size_t num_variables) {
  const std::vector<std::string>& var_names = names.variables;
  const std::vector<std::string>& node_names = names.nodes;
  const std::size_t num_nodes = node_names.size();
  Obj s(js, sptr, {"var", "var_name", "node", "node_name", "param", "range", "steps", "loc"});
  SweepAxis a;
  a.var = s.get<int>("var");
  check_index(a.var, -1, num_variables, s.at("var"), "variable");
  if (a.var >= 0)
    check_name(s.opt("var_name"), s.at("var_name"), var_names[std::size_t(a.var)]);
  else if (s.opt("var_name"))
    fail(s.at("var_name"), "var_name given but var is -1");
  a.node = s.get<int>("node");
  check_index(a.node, -1, num_nodes, s.at("node"), "node");
  if (a.node >= 0)
    check_name(s.opt("node_name"), s.at("node_name"), node_names[std::size_t(a.node)]);
  else if (s.opt("node_name"))
    fail(s.at("node_name"), "node_name given but node is -1");
  a.param = s.get<std::string>("param");
  a.range = s.get<Range>("range");
  a.steps = s.get<int>("steps");
  a.loc = s.loc("loc", ctx);
  return a;
}

Verify read_verify(const Obj& o, const Program& p, const ExprContext& ctx, const Names& names) {
  const std::vector<std::string>& var_names = names.variables;
  const std::vector<std::string>& node_names = names.nodes;
  const std::size_t num_nodes = node_names.size();
  Verify v;
  for_each(o, "init", [&](const json& ji, const std::string& iptr) {
    Obj i(ji, iptr, {"var", "var_name", "range", "loc"});
    InitRange r;
    r.var = i.get<int>("var");
    check_index(r.var, 0, p.variables.size(), i.at("var"), "variable");
    check_name(i.opt("var_name"), i.at("var_name"), var_names[std::size_t(r.var)]);
    r.range = i.get<Range>("range");
    r.loc = i.loc("loc", ctx);
    v.init.push_back(r);
  });
  const json& h = o.req("horizon_s");
  if (!h.is_null()) v.horizon_s = get_double(h, o.at("horizon_s"));
  for_each(o, "safe", [&](const json& js, const std::string& sptr) {
    Obj s(js, sptr, {"label", "predicate", "loc"});
    SafeProperty sp;
    sp.label = s.get<std::string>("label");
    sp.predicate = read_expr(s.req("predicate"), s.at("predicate"), ctx, 1);
    sp.loc = s.loc("loc", ctx);
    v.safe.push_back(std::move(sp));
  });
  for_each(o, "reach", [&](const json& jr, const std::string& rptr) {
    Obj r(jr, rptr, {"node", "node_name", "within_s", "loc"});
    ReachProperty rp;
    rp.node = r.get<int>("node");
    check_index(rp.node, kEndNode, num_nodes, r.at("node"), "node");
    check_name(r.opt("node_name"), r.at("node_name"),
               rp.node == kEndNode ? kEndName : node_names[std::size_t(rp.node)]);
    rp.within_s = r.get<double>("within_s");
    rp.loc = r.loc("loc", ctx);
    v.reach.push_back(rp);
  });
  for_each(o, "sweeps", [&](const json& js, const std::string& sptr) {
    v.sweeps.push_back(read_sweep(js, sptr, ctx, names, p.variables.size()));
  });
  v.loc = o.loc("loc", ctx);
  return v;
}

// The version first: a document of another version may differ in anything else.
void check_schema_version(const json& doc) {
  if (!doc.is_object())
    fail("", std::string("an IR document is a JSON object, found ") + type_name(doc));
  auto sv = doc.find("schema_version");
  const std::string supported = "this reader supports schema_version " +
                                std::to_string(kSchemaVersion) + ": recompile the spec";
  if (sv == doc.end()) fail("", "missing 'schema_version' (" + supported + ")");
  if (!sv->is_number_integer())
    fail("/schema_version", std::string("expected an integer, found ") + type_name(*sv));
  if (*sv != kSchemaVersion)
    fail("/schema_version", "unsupported schema_version " + sv->dump() + " (" + supported + ")");
}

Program read_program(const json& doc) {
  check_schema_version(doc);
  Obj top(doc, "",
          {"schema_version", "files", "interface", "types", "variables", "nodes", "initial_node",
           "initial_node_name", "initial_loc", "verify"});
  Program p;
  p.schema_version = kSchemaVersion;
  for_each(top, "files",
           [&](const json& j, const std::string& ptr) { p.files.push_back(get_string(j, ptr)); });
  ExprContext ctx;
  ctx.num_files = static_cast<int>(p.files.size());
  ctx.check_inputs = true;
  p.interface = read_interface(top, ctx);
  for_each(top, "types", [&](const json& j, const std::string& ptr) {
    p.types.push_back(read_type(j, ptr, ctx));
  });
  std::vector<std::string> var_names;
  for_each(top, "variables", [&](const json& j, const std::string& ptr) {
    p.variables.push_back(read_variable(j, ptr, ctx));
    var_names.push_back(p.variables.back().name);
  });
  ctx.variables = &var_names;
  // Node names first: transitions and in_node leaves may refer to later nodes.
  std::vector<std::string> node_names;
  for_each(top, "nodes", [&](const json& j, const std::string& ptr) {
    Obj o(j, ptr,
          {"name", "type", "type_index", "params", "inputs", "flows", "entry", "invariant",
           "events", "transitions", "loc", "name_loc"});
    node_names.push_back(o.get<std::string>("name"));
  });
  ctx.nodes = &node_names;
  const Names names{var_names, node_names};
  const std::size_t num_nodes = node_names.size();
  for_each(top, "nodes", [&](const json& j, const std::string& ptr) {
    p.nodes.push_back(read_node(j, ptr, p, ctx, names));
  });

  // -1 is both "End" and "not set" (a program under construction); anything else must exist.
  p.initial_node = top.get<int>("initial_node");
  check_index(p.initial_node, -1, num_nodes, top.at("initial_node"), "node");
  check_name(top.opt("initial_node_name"), top.at("initial_node_name"),
             p.initial_node == kEndNode ? kEndName : node_names[std::size_t(p.initial_node)]);
  p.initial_loc = top.loc("initial_loc", ctx);

  const json& jv = top.req("verify");
  if (!jv.is_null()) {
    Obj o(jv, top.at("verify"), {"init", "horizon_s", "safe", "reach", "sweeps", "loc"});
    p.verify = read_verify(o, p, ctx, names);
  }
  // The rules beyond the shape (the compiler's rules): one validator for both.
  const auto problems = validate(p);
  if (!problems.empty()) fail(problems.front().pointer, problems.front().message);
  return p;
}

// Duplicate keys would silently keep the last value: the parser's callback refuses them.
class DuplicateKeyCheck {
 public:
  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        keys_.emplace_back();
        break;
      case json::parse_event_t::object_end:
        if (!keys_.empty()) keys_.pop_back();
        break;
      case json::parse_event_t::key:
        if (!keys_.empty() && !keys_.back().insert(parsed.get<std::string>()).second)
          throw IrFormatError("duplicate key '" + parsed.get<std::string>() +
                              "' in an object at nesting depth " + std::to_string(depth));
        break;
      default:
        break;
    }
    return true;
  }

 private:
  std::vector<std::set<std::string>> keys_;
};

}  // namespace

Program program_from_json(const json& document) {
  return read_program(document);
}

Expr expr_from_json(const json& j, const std::string& pointer) {
  return read_expr(j, pointer, ExprContext{}, 1);
}

bool is_ir_path(std::string_view path) {
  constexpr std::string_view suffix = ".ir.json";
  return path.size() > suffix.size() && path.ends_with(suffix);
}

Program read_ir_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "' for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error("error reading '" + path + "'");
  return read_ir_text(text.str(), path);
}

Program read_ir_text(const std::string& text, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text, DuplicateKeyCheck{});
  } catch (const IrFormatError& e) {
    throw IrFormatError(name + ": " + e.what());
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for numbers that overflow a double (1e400)
    throw IrFormatError(name + ": not valid JSON: " + e.what());
  }
  try {
    return program_from_json(doc);
  } catch (const IrFormatError& e) {
    throw IrFormatError(name + ": " + e.what());
  }
}

}  // namespace mmca::ir
