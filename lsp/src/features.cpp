// The language features on one analysed document: diagnostics, hover (a node's TYPE, a
// parameter, an event, a transition target), go to definition, completion, document symbols.
// Everything is found from the syntax trees of the files the compiler loaded (the spec, its
// imports, the INTERFACE library), so a primitive declared in the robot library is as visible
// as one in the spec.
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "internal.hpp"
#include "mmca/dsl/lexer.hpp"
#include "mmca/lsp/server.hpp"

namespace mmca::lsp::detail {

namespace ast = dsl::ast;
using nlohmann::json;

std::string Env::uri(dsl::FileId f) const {
  if (f == a.doc) return doc_uri;
  const std::string& p = a.result.sources.path(f);
  return path_to_uri(p.empty() ? a.result.sources.name(f) : p);
}

json Env::range(const dsl::SourceRange& r) const {
  return {{"start", offset_to_position(text(r.file), r.begin, utf8)},
          {"end", offset_to_position(text(r.file), r.end, utf8)}};
}

json Env::location(const dsl::SourceRange& r) const {
  return {{"uri", uri(r.file)}, {"range", range(r)}};
}

namespace {

// ---- lookup over every loaded file ------------------------------------------------------------

struct PrimitiveRef {
  dsl::FileId file;
  const ast::Primitive* decl;
};

std::optional<PrimitiveRef> find_primitive(const Env& env, std::string_view name) {
  for (const ast::File& f : env.a.files)
    for (const ast::Primitive& p : f.primitives)
      if (p.name.text == name) return PrimitiveRef{f.file, &p};
  return std::nullopt;
}

const ast::InterfaceDecl* find_interface(const Env& env, std::string_view name) {
  for (const ast::File& f : env.a.files)
    for (const ast::InterfaceDecl& d : f.interfaces)
      if (d.name.text == name) return &d;
  return nullptr;
}

const ast::File& doc_ast(const Env& env) {
  return env.a.files.at(static_cast<std::size_t>(env.a.doc));
}

std::string_view node_name(const ast::Node& n) {
  return n.names.empty() ? "" : n.names[0].value.text;
}
std::string_view node_type(const ast::Node& n) {
  return n.types.empty() ? "" : n.types[0].value.text;
}

const ast::Node* find_node(const Env& env, std::string_view name) {
  for (const ast::Node& n : doc_ast(env).nodes)
    if (node_name(n) == name) return &n;
  return nullptr;
}

bool at(const dsl::SourceRange& r, std::uint32_t offset) {
  return r.valid() && r.begin <= offset && offset <= r.end;
}

// ---- text ----------------------------------------------------------------------------------

// A declaration's source text on one line (white space runs collapsed, comments kept out).
std::string one_line(std::string_view text) {
  std::string out;
  bool space = false, comment = false;
  for (char c : text) {
    if (c == '%') comment = true;
    if (c == '\n' || c == '\r') comment = false;
    if (comment) continue;
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

std::string where(const Env& env, const dsl::SourceRange& r) {
  const auto lc = env.a.result.sources.line_col(r.file, r.begin);
  return std::filesystem::path(env.a.result.sources.name(r.file)).filename().string() + ":" +
         std::to_string(lc.line);
}

template <typename T, typename R>
void list_decls(const Env& env, dsl::FileId f, const char* title, const std::vector<T>& items,
                R T::*range, std::ostringstream& md) {
  if (items.empty()) return;
  md << "\n**" << title << "**\n";
  for (const T& item : items)
    md << "- `" << one_line(env.a.result.sources.text({f, (item.*range).begin, (item.*range).end}))
       << ";`\n";
}

// The contract of a primitive type as Markdown: parameters with units, ranges and defaults as
// declared, the events (with their guards), the model (VAR, INPUT, ENTRY, FLOW, INVARIANT).
std::string contract(const Env& env, const PrimitiveRef& p) {
  std::ostringstream md;
  md << "**PRIMITIVE " << p.decl->name.text << "** — " << where(env, p.decl->name.range) << "\n";
  list_decls(env, p.file, "Parameters", p.decl->params, &ast::ParamDecl::range_of_decl, md);
  list_decls(env, p.file, "Events", p.decl->events, &ast::EventDecl::range, md);
  std::ostringstream model;
  list_decls(env, p.file, "Variables", p.decl->vars, &ast::VarDecl::decl_range, model);
  list_decls(env, p.file, "Inputs", p.decl->inputs, &ast::InputDecl::decl_range, model);
  list_decls(env, p.file, "Entry", p.decl->entries, &ast::EntryDecl::range, model);
  list_decls(env, p.file, "Flows", p.decl->flows, &ast::FlowDecl::range, model);
  list_decls(env, p.file, "Invariants", p.decl->invariants, &ast::InvariantDecl::range, model);
  if (model.str().empty()) {
    md << "\nNo model: a C++ implementation of the type runs it.\n";
  } else {
    md << "\n*Model*\n" << model.str();
  }
  return md.str();
}

json markdown(const Env& env, const std::string& value, const dsl::SourceRange& r) {
  return {{"contents", {{"kind", "markdown"}, {"value", value}}}, {"range", env.range(r)}};
}

std::string decl_line(const Env& env, dsl::FileId f, const dsl::SourceRange& r) {
  return "`" + one_line(env.a.result.sources.text({f, r.begin, r.end})) + ";` — " +
         where(env, {f, r.begin, r.end});
}

// What sits at `offset`: the identifier and what it refers to. Each case fills `hover` text and
// a `target` range for go to definition.
struct Hit {
  dsl::SourceRange ident;
  std::string hover;
  std::optional<dsl::SourceRange> target;
};

std::optional<Hit> hit_in_node(const Env& env, const ast::Node& n, std::uint32_t offset) {
  const auto prim = find_primitive(env, node_type(n));
  for (const ast::NodeField& t : n.types) {
    if (!at(t.value.range, offset)) continue;
    if (!prim)
      return Hit{t.value.range, "unknown primitive type `" + std::string(t.value.text) + "`", {}};
    return Hit{t.value.range, contract(env, *prim), prim->decl->name.range};
  }
  for (const ast::NodeField& f : n.names)
    if (at(f.value.range, offset))
      return Hit{f.value.range,
                 "**node " + std::string(f.value.text) + "** : " + std::string(node_type(n)),
                 f.value.range};
  for (const ast::ParamAssign& pa : n.params) {
    if (!at(pa.name.range, offset)) continue;
    if (prim)
      for (const ast::ParamDecl& d : prim->decl->params)
        if (d.name.text == pa.name.text)
          return Hit{pa.name.range,
                     "parameter of " + std::string(node_type(n)) + ": " +
                         decl_line(env, prim->file, d.range_of_decl),
                     d.name.range};
    return Hit{
        pa.name.range,
        "`" + std::string(pa.name.text) + "` is not a parameter of " + std::string(node_type(n)),
        {}};
  }
  for (const ast::TransitionItem& tr : n.transitions) {
    if (at(tr.event.range, offset)) {
      if (prim)
        for (const ast::EventDecl& e : prim->decl->events)
          if (e.name.text == tr.event.text)
            return Hit{tr.event.range,
                       "event of " + std::string(node_type(n)) + ": " +
                           decl_line(env, prim->file, e.range),
                       e.name.range};
      return Hit{
          tr.event.range,
          "`" + std::string(tr.event.text) + "` is not an event of " + std::string(node_type(n)),
          {}};
    }
    if (at(tr.target.range, offset)) {
      if (tr.target.text == "End") return Hit{tr.target.range, "`End`: the terminal node", {}};
      if (const ast::Node* target = find_node(env, tr.target.text))
        return Hit{
            tr.target.range,
            "**node " + std::string(tr.target.text) + "** : " + std::string(node_type(*target)),
            target->names[0].value.range};
      return Hit{tr.target.range, "no node `" + std::string(tr.target.text) + "`", {}};
    }
  }
  return std::nullopt;
}

std::optional<Hit> hit_at(const Env& env, std::uint32_t offset) {
  const ast::File& file = doc_ast(env);
  for (const ast::InterfaceHeader& h : file.interface_headers) {
    if (!at(h.name.range, offset)) continue;
    const ast::InterfaceDecl* d = find_interface(env, h.name.text);
    if (!d) return Hit{h.name.range, "interface `" + std::string(h.name.text) + "` not found", {}};
    std::ostringstream md;
    md << "**INTERFACE " << d->name.text << "** — " << where(env, d->name.range) << "\n";
    for (const ast::Channel& c : d->channels)
      md << "- `" << one_line(env.a.result.sources.text(c.range)) << ";`\n";
    return Hit{h.name.range, md.str(), d->name.range};
  }
  for (const ast::InitNodeHeader& h : file.initnode_headers) {
    if (!at(h.name.range, offset)) continue;
    const ast::Node* n = find_node(env, h.name.text);
    if (!n) return Hit{h.name.range, "no node `" + std::string(h.name.text) + "`", {}};
    return Hit{h.name.range,
               "**initial node " + std::string(h.name.text) + "** : " + std::string(node_type(*n)),
               n->names[0].value.range};
  }
  for (const ast::Import& imp : file.imports) {
    if (!at(imp.path_range, offset)) continue;
    const auto dir = std::filesystem::path(env.a.result.sources.name(env.a.doc)).parent_path();
    const auto id = env.a.result.sources.find_file((dir / imp.path).lexically_normal().string());
    if (!id) return Hit{imp.path_range, "not loaded: " + imp.path, {}};
    return Hit{imp.path_range, "`" + env.a.result.sources.name(*id) + "`",
               dsl::SourceRange{*id, 0, 0}};
  }
  for (const ast::Node& n : file.nodes)
    if (at(n.range, offset))
      if (auto h = hit_in_node(env, n, offset)) return h;
  for (const ast::Primitive& p : file.primitives)
    if (at(p.name.range, offset))
      return Hit{p.name.range, contract(env, {env.a.doc, &p}), p.name.range};
  return std::nullopt;
}

}  // namespace

json diagnostics(const Env& env) {
  json out = json::array();
  const dsl::SourceManager& sources = env.a.result.sources;
  for (const dsl::Diagnostic& d : env.a.result.diagnostics) {
    json j;
    std::string message = d.message;
    if (d.range.valid() && d.range.file == env.a.doc) {
      j["range"] = env.range(d.range);
    } else {
      // Elsewhere (a library): shown at the top of the document, saying where.
      j["range"] = env.range({env.a.doc, 0, 0});
      if (d.range.valid()) {
        const auto lc = sources.line_col(d.range.file, d.range.begin);
        message.insert(0, sources.name(d.range.file) + ":" + std::to_string(lc.line) + ":" +
                              std::to_string(lc.column) + ": ");
      }
    }
    j["severity"] = d.severity == dsl::Severity::Error     ? 1
                    : d.severity == dsl::Severity::Warning ? 2
                                                           : 3;
    j["code"] = d.code;
    j["source"] = "mmca";
    json related = json::array();
    for (const dsl::DiagNote& n : d.notes) {
      if (n.range.valid())
        related.push_back(
            {{"location", env.location(n.range)}, {"message", dsl::valid_utf8(n.message)}});
      else
        message += "\nnote: " + n.message;
    }
    j["message"] = dsl::valid_utf8(message);
    if (!related.empty()) j["relatedInformation"] = related;
    out.push_back(std::move(j));
  }
  return out;
}

json hover(const Env& env, std::uint32_t offset) {
  const auto h = hit_at(env, offset);
  if (!h) return nullptr;
  return markdown(env, h->hover, h->ident);
}

json definition(const Env& env, std::uint32_t offset) {
  const auto h = hit_at(env, offset);
  if (!h || !h->target) return nullptr;
  return env.location(*h->target);
}

}  // namespace mmca::lsp::detail
