// JSON writer of the IR (docs/ir.md documents every key); the reader is ir_json_read.cpp.
//
// The reader is strict: every required key must be present with the right type, unknown keys are
// rejected, every index must point at something that exists, and every error names the JSON
// pointer (RFC 6901) of the offending value. The writer refuses non-finite numbers (JSON has no
// NaN or infinity), so that everything it writes the reader accepts.
#include "mmca/ir/ir_json.hpp"

#include "json_pointer.hpp"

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

// ---- writer ---------------------------------------------------------------------------------

class Writer {
 public:
  explicit Writer(const Program* program) : program_(program) {}

  json number(double v, const std::string& ptr) const {
    if (!std::isfinite(v))
      fail(ptr, std::string("cannot write the non-finite number ") +
                    (std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf")) +
                    " (the IR holds finite numbers only)");
    return json(v);
  }

  void put_loc(json& obj, const char* key, const SourceLoc& loc) const {
    if (loc == SourceLoc{}) return;  // absent key = no location
    obj[key] = json{{"file", loc.file},
                    {"line", loc.line},
                    {"column", loc.column},
                    {"end_line", loc.end_line},
                    {"end_column", loc.end_column}};
  }

  json range(const Range& r, const std::string& ptr) const {
    return json{{"lo", number(r.lo, child(ptr, "lo"))}, {"hi", number(r.hi, child(ptr, "hi"))}};
  }
  json opt_range(const std::optional<Range>& r, const std::string& ptr) const {
    return r ? range(*r, ptr) : json(nullptr);
  }

  // Names for readability: written only when the index resolves.
  void put_var_name(json& obj, const char* key, int var) const {
    if (program_ && var >= 0 && static_cast<std::size_t>(var) < program_->variables.size())
      obj[key] = program_->variables[static_cast<std::size_t>(var)].name;
  }
  void put_node_name(json& obj, const char* key, int node) const {
    if (!program_) return;
    if (node == kEndNode)
      obj[key] = "End";
    else if (node >= 0 && static_cast<std::size_t>(node) < program_->nodes.size())
      obj[key] = program_->nodes[static_cast<std::size_t>(node)].name;
  }

  json expr(const Expr& e, const std::string& ptr, const Node* node) const {
    json j;
    j["op"] = op_name(e.op);
    // `value` and `index` belong to constants and indexed leaves; on any other node they are
    // written only when they differ from the defaults, so that even hand-built trees round-trip.
    const bool indexed = e.op == Op::Var || e.op == Op::Input || e.op == Op::InNode;
    if (e.op == Op::Const || e.value != 0.0 || std::signbit(e.value))
      j["value"] = number(e.value, child(ptr, "value"));
    if (indexed || e.index != -1) j["index"] = e.index;
    if (e.op == Op::Var) {
      put_var_name(j, "name", e.index);
    } else if (e.op == Op::Input) {
      if (node && e.index >= 0 && static_cast<std::size_t>(e.index) < node->inputs.size())
        j["name"] = node->inputs[static_cast<std::size_t>(e.index)].name;
    } else if (e.op == Op::InNode) {
      put_node_name(j, "name", e.index);
    }
    if (!e.dim.dimensionless()) j["dim"] = to_string(e.dim);
    if (e.boolean) j["boolean"] = true;
    put_loc(j, "loc", e.loc);
    if (!e.args.empty() || op_arity(e.op) > 0) {
      json args = json::array();
      const std::string aptr = child(ptr, "args");
      for (std::size_t i = 0; i < e.args.size(); ++i)
        args.push_back(expr(e.args[i], child(aptr, i), node));
      j["args"] = std::move(args);
    }
    return j;
  }

  json program(const Program& p) const {
    json doc;
    doc["schema_version"] = p.schema_version;
    doc["files"] = p.files;

    json iface;
    iface["name"] = p.interface.name;
    iface["channels"] = json::array();
    for (std::size_t i = 0; i < p.interface.channels.size(); ++i) {
      const Channel& c = p.interface.channels[i];
      json jc;
      jc["name"] = c.name;
      jc["size"] = c.size;
      jc["units"] = json::array();
      for (const Dim& d : c.units) jc["units"].push_back(to_string(d));
      jc["rate_hz"] = number(c.rate_hz, child(child("/interface/channels", i), "rate_hz"));
      put_loc(jc, "loc", c.loc);
      iface["channels"].push_back(std::move(jc));
    }
    put_loc(iface, "loc", p.interface.loc);
    doc["interface"] = std::move(iface);

    doc["types"] = json::array();
    for (std::size_t t = 0; t < p.types.size(); ++t) {
      const PrimitiveType& type = p.types[t];
      const std::string tptr = child("/types", t);
      json jt;
      jt["name"] = type.name;
      jt["params"] = json::array();
      for (std::size_t k = 0; k < type.params.size(); ++k) {
        const ParamDecl& d = type.params[k];
        const std::string ptr = child(child(tptr, "params"), k);
        json jd;
        jd["name"] = d.name;
        jd["kind"] = param_kind_name(d.kind);
        jd["dim"] = to_string(d.dim);
        jd["range"] = opt_range(d.range, child(ptr, "range"));
        jd["has_default"] = d.has_default;
        put_loc(jd, "loc", d.loc);
        jt["params"].push_back(std::move(jd));
      }
      jt["events"] = type.events;
      if (!type.fault_events.empty()) jt["fault_events"] = type.fault_events;
      jt["has_model"] = type.has_model;
      put_loc(jt, "loc", type.loc);
      doc["types"].push_back(std::move(jt));
    }

    doc["variables"] = json::array();
    for (std::size_t v = 0; v < p.variables.size(); ++v) {
      const Variable& var = p.variables[v];
      json jv;
      jv["name"] = var.name;
      jv["dim"] = to_string(var.dim);
      jv["range"] = opt_range(var.range, child(child("/variables", v), "range"));
      put_loc(jv, "loc", var.loc);
      if (var.builtin) jv["builtin"] = true;
      doc["variables"].push_back(std::move(jv));
    }

    doc["nodes"] = json::array();
    for (std::size_t n = 0; n < p.nodes.size(); ++n)
      doc["nodes"].push_back(node(p.nodes[n], child("/nodes", n)));

    doc["initial_node"] = p.initial_node;
    put_node_name(doc, "initial_node_name", p.initial_node);
    put_loc(doc, "initial_loc", p.initial_loc);
    doc["verify"] = p.verify ? verify(*p.verify) : json(nullptr);
    return doc;
  }

  json node(const Node& n, const std::string& nptr) const {
    json jn;
    jn["name"] = n.name;
    jn["type"] = n.type;
    jn["type_index"] = n.type_index;
    jn["params"] = json::array();
    for (std::size_t k = 0; k < n.params.size(); ++k)
      jn["params"].push_back(param_value(n.params[k], child(child(nptr, "params"), k)));
    jn["inputs"] = json::array();
    for (std::size_t k = 0; k < n.inputs.size(); ++k) {
      const Input& in = n.inputs[k];
      json ji;
      ji["name"] = in.name;
      ji["dim"] = to_string(in.dim);
      ji["range"] = range(in.range, child(child(child(nptr, "inputs"), k), "range"));
      put_loc(ji, "loc", in.loc);
      jn["inputs"].push_back(std::move(ji));
    }
    jn["flows"] = json::array();
    for (std::size_t k = 0; k < n.flows.size(); ++k) {
      const Flow& f = n.flows[k];
      json jf;
      jf["var"] = f.var;
      put_var_name(jf, "var_name", f.var);
      jf["rhs"] = expr(f.rhs, child(child(child(nptr, "flows"), k), "rhs"), &n);
      put_loc(jf, "loc", f.loc);
      jn["flows"].push_back(std::move(jf));
    }
    jn["entry"] = entry(n, nptr);
    jn["invariant"] =
        n.invariant ? expr(*n.invariant, child(nptr, "invariant"), &n) : json(nullptr);
    jn["events"] = json::array();
    for (std::size_t k = 0; k < n.events.size(); ++k) {
      const Event& ev = n.events[k];
      json je;
      je["name"] = ev.name;
      je["guard"] =
          ev.guard ? expr(*ev.guard, child(child(child(nptr, "events"), k), "guard"), &n) : json();
      if (ev.fault) je["fault"] = true;
      put_loc(je, "loc", ev.loc);
      jn["events"].push_back(std::move(je));
    }
    jn["transitions"] = transitions(n);
    put_loc(jn, "loc", n.loc);
    put_loc(jn, "name_loc", n.name_loc);
    return jn;
  }

  json param_value(const ParamValue& v, const std::string& ptr) const {
    json jv;
    jv["name"] = v.name;
    jv["kind"] = param_kind_name(v.kind);
    jv["number"] = number(v.number, child(ptr, "number"));
    jv["numbers"] = json::array();
    for (std::size_t i = 0; i < v.numbers.size(); ++i)
      jv["numbers"].push_back(number(v.numbers[i], child(child(ptr, "numbers"), i)));
    jv["symbol"] = v.symbol;
    jv["dim"] = to_string(v.dim);
    jv["is_default"] = v.is_default;
    put_loc(jv, "loc", v.loc);
    return jv;
  }

  // The range resets first (applied first), then the assignments: one list, two forms.
  json entry(const Node& n, const std::string& nptr) const {
    json list = json::array();
    for (std::size_t k = 0; k < n.entry_ranges.size(); ++k) {
      const RangeReset& r = n.entry_ranges[k];
      json jr;
      jr["var"] = r.var;
      put_var_name(jr, "var_name", r.var);
      jr["lo"] = expr(r.lo, child(child(child(nptr, "entry"), k), "lo"), &n);
      jr["hi"] = expr(r.hi, child(child(child(nptr, "entry"), k), "hi"), &n);
      put_loc(jr, "loc", r.loc);
      list.push_back(std::move(jr));
    }
    for (std::size_t k = 0; k < n.entry.size(); ++k) {
      const Reset& r = n.entry[k];
      const std::size_t at = n.entry_ranges.size() + k;
      json jr;
      jr["var"] = r.var;
      put_var_name(jr, "var_name", r.var);
      jr["value"] = expr(r.value, child(child(child(nptr, "entry"), at), "value"), &n);
      put_loc(jr, "loc", r.loc);
      list.push_back(std::move(jr));
    }
    return list;
  }

  json transitions(const Node& n) const {
    json list = json::array();
    for (const Transition& t : n.transitions) {
      json jt;
      jt["event"] = t.event;
      if (t.event >= 0 && static_cast<std::size_t>(t.event) < n.events.size())
        jt["event_name"] = n.events[static_cast<std::size_t>(t.event)].name;
      jt["target"] = t.target;
      put_node_name(jt, "target_name", t.target);
      put_loc(jt, "loc", t.loc);
      list.push_back(std::move(jt));
    }
    return list;
  }

  json verify(const Verify& v) const {
    const std::string vptr = "/verify";
    json jv;
    jv["init"] = json::array();
    for (std::size_t k = 0; k < v.init.size(); ++k) {
      const InitRange& r = v.init[k];
      json ji;
      ji["var"] = r.var;
      put_var_name(ji, "var_name", r.var);
      ji["range"] = range(r.range, child(child(child(vptr, "init"), k), "range"));
      put_loc(ji, "loc", r.loc);
      jv["init"].push_back(std::move(ji));
    }
    jv["horizon_s"] = v.horizon_s ? number(*v.horizon_s, child(vptr, "horizon_s")) : json();
    jv["safe"] = json::array();
    for (std::size_t k = 0; k < v.safe.size(); ++k) {
      const SafeProperty& s = v.safe[k];
      json js;
      js["label"] = s.label;
      js["predicate"] =
          expr(s.predicate, child(child(child(vptr, "safe"), k), "predicate"), nullptr);
      put_loc(js, "loc", s.loc);
      jv["safe"].push_back(std::move(js));
    }
    jv["reach"] = json::array();
    for (std::size_t k = 0; k < v.reach.size(); ++k) {
      const ReachProperty& r = v.reach[k];
      json jr;
      jr["node"] = r.node;
      put_node_name(jr, "node_name", r.node);
      jr["within_s"] = number(r.within_s, child(child(child(vptr, "reach"), k), "within_s"));
      put_loc(jr, "loc", r.loc);
      jv["reach"].push_back(std::move(jr));
    }
    jv["sweeps"] = json::array();
    for (std::size_t k = 0; k < v.sweeps.size(); ++k) {
      const SweepAxis& s = v.sweeps[k];
      json js;
      js["var"] = s.var;
      put_var_name(js, "var_name", s.var);
      js["node"] = s.node;
      if (s.node >= 0) put_node_name(js, "node_name", s.node);
      js["param"] = s.param;
      js["range"] = range(s.range, child(child(child(vptr, "sweeps"), k), "range"));
      js["steps"] = s.steps;
      put_loc(js, "loc", s.loc);
      jv["sweeps"].push_back(std::move(js));
    }
    put_loc(jv, "loc", v.loc);
    return jv;
  }

 private:
  const Program* program_;
};

}  // namespace

json to_json(const Program& program) {
  return Writer(&program).program(program);
}

json to_json(const Expr& e) {
  return Writer(nullptr).expr(e, "", nullptr);
}

void write_ir_file(const Program& program, const std::string& path) {
  // Serialize first: a Program the writer refuses leaves the file system untouched.
  write_output_file(path, to_json(program).dump(2) + "\n");
}

}  // namespace mmca::ir
