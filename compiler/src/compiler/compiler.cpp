// compile_file / compile_source: parse the spec, load what it names, check and lower.
#include "mmca/compiler/compiler.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "internal.hpp"
#include "mmca/dsl/parser.hpp"

namespace mmca::compiler {

bool CompileResult::has_errors() const {
  return dsl::has_errors(diagnostics);
}

namespace {
int rebind(ir::Expr& e, int param, double value) {
  int n = 0;
  if (e.op == ir::Op::Const && e.index == param) {
    e.value = value;
    return 1;
  }
  for (auto& a : e.args) n += rebind(a, param, value);
  return n;
}
}  // namespace

int rebind_param(ir::Node& node, std::size_t param, double value) {
  if (param >= node.params.size()) return 0;
  node.params[param].number = value;
  const int p = static_cast<int>(param);
  int n = 0;
  for (auto& f : node.flows) n += rebind(f.rhs, p, value);
  for (auto& r : node.entry) n += rebind(r.value, p, value);
  for (auto& r : node.entry_ranges) n += rebind(r.lo, p, value) + rebind(r.hi, p, value);
  if (node.invariant) n += rebind(*node.invariant, p, value);
  for (auto& ev : node.events)
    if (ev.guard) n += rebind(*ev.guard, p, value);
  return n;
}

namespace detail {

namespace fs = std::filesystem;

namespace {

// Directories searched for `X.mmca` of `INTERFACE = X;`, in order.
std::vector<std::string> library_path(const Options& options) {
  std::vector<std::string> dirs = options.lib_dirs;
  if (options.use_mmca_path) {
    if (const char* env = std::getenv("MMCA_PATH")) {
      std::string_view s(env);
      while (!s.empty()) {
        const std::size_t colon = s.find(':');
        const std::string_view dir = s.substr(0, colon);
        if (!dir.empty()) dirs.emplace_back(dir);
        if (colon == std::string_view::npos) break;
        s.remove_prefix(colon + 1);
      }
    }
  }
  if (options.use_robot_lib) {
    std::string dir =
        options.robot_lib_dir.empty() ? default_robot_lib_dir() : options.robot_lib_dir;
    if (!dir.empty()) dirs.push_back(std::move(dir));
  }
  return dirs;
}

bool is_regular_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// Why `path` cannot be read as a source file: "" when it is a regular file.
std::string not_a_source(const std::string& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return "no such file";
  if (fs::is_directory(st)) return "it is a directory";
  if (!fs::is_regular_file(st)) return "not a regular file";
  return "";
}

// Parses a newly loaded file and appends it.
void add_file(dsl::SourceManager& sources, dsl::DiagnosticEngine& diagnostics, dsl::FileId id,
              bool library, Loaded& out) {
  LoadedFile lf;
  lf.id = id;
  lf.library = library;
  lf.ast = dsl::parse_file(sources, id, diagnostics);
  out.files.push_back(std::move(lf));
}

bool already_loaded(const Loaded& out, dsl::FileId id) {
  for (const auto& f : out.files)
    if (f.id == id) return true;
  return false;
}

// Loads the imports of files[from..] (and of what they import), breadth first.
void load_imports(dsl::SourceManager& sources, dsl::DiagnosticEngine& diagnostics, std::size_t from,
                  Loaded& out) {
  for (std::size_t i = from; i < out.files.size(); ++i) {
    // Copy what is needed: out.files grows inside the loop.
    const dsl::FileId importer = out.files[i].id;
    const std::vector<ast::Import> imports = out.files[i].ast.imports;
    for (const auto& imp : imports) {
      fs::path p(imp.path);
      if (p.is_relative()) p = fs::path(sources.name(importer)).parent_path() / p;
      const std::string path = p.lexically_normal().string();
      std::string error;
      std::optional<dsl::FileId> id;
      error = imp.path.empty() ? "empty path" : not_a_source(path);
      if (error.empty()) id = sources.load_file(path, error);
      if (!id) {
        auto& d = diagnostics.report(DiagKind::ImportNotFound, imp.path_range,
                                     "cannot import '" + imp.path + "': " + error);
        d.note("searched " + path + " (relative to the importing file)");
        d.extra = {{"searched", nlohmann::json::array({dsl::valid_utf8(path)})}};
        continue;
      }
      if (!already_loaded(out, *id)) add_file(sources, diagnostics, *id, true, out);
    }
  }
}

bool declares_interface(const Loaded& out, std::string_view name) {
  for (const auto& f : out.files)
    for (const auto& d : f.ast.interfaces)
      if (d.name.text == name) return true;
  return false;
}

}  // namespace

void load_dependencies(dsl::SourceManager& sources, dsl::DiagnosticEngine& diagnostics,
                       const Options& options, Loaded& out) {
  load_imports(sources, diagnostics, 0, out);

  const auto& headers = out.files[0].ast.interface_headers;
  if (headers.empty()) return;
  out.interface_header = &headers[0];
  for (std::size_t i = 1; i < headers.size(); ++i)
    diagnostics
        .report(DiagKind::DuplicateHeader, headers[i].range,
                "a second 'INTERFACE = ' header (a spec runs on one interface)")
        .note("the first is here", headers[0].range);

  const std::string name(out.interface_header->name.text);
  if (declares_interface(out, name)) return;  // declared in the spec or an import

  std::vector<std::string> searched;
  for (const auto& dir : library_path(options)) {
    const std::string candidate = (fs::path(dir) / (name + ".mmca")).lexically_normal().string();
    searched.push_back(candidate);
    if (!is_regular_file(candidate)) continue;
    std::string error;
    auto id = sources.load_file(candidate, error);
    if (!id) continue;  // unreadable: keep searching (it is listed as searched)
    const std::size_t first_new = out.files.size();
    if (!already_loaded(out, *id)) add_file(sources, diagnostics, *id, true, out);
    load_imports(sources, diagnostics, first_new, out);
    if (!declares_interface(out, name)) {
      std::string message = "library '" + candidate;
      message += "' does not declare 'INTERFACE " + name + "'";
      diagnostics.report(DiagKind::InterfaceNotDeclared, out.interface_header->name.range, message)
          .note("loaded because of this header");
    }
    return;
  }
  out.interface_missing = true;
  auto& d = diagnostics.report(
      DiagKind::InterfaceNotFound, out.interface_header->name.range,
      "interface '" + name + "' not found: no library '" + name + ".mmca' in the library path");
  if (searched.empty())
    d.note("the library path is empty (no --lib, no MMCA_PATH, no robot library)");
  for (const auto& s : searched) d.note("searched " + s);
  d.note("add a directory with --lib DIR or MMCA_PATH");
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : searched) list.push_back(dsl::valid_utf8(s));
  d.extra = {{"searched", std::move(list)}};
}

ir::SourceLoc LocResolver::operator()(const SourceRange& r) const {
  if (!sources_.valid(r.file)) return {};
  const dsl::ResolvedRange rr = sources_.resolve(r, hints_[static_cast<std::size_t>(r.file)]);
  ir::SourceLoc loc;
  loc.file = r.file;
  loc.line = rr.start.line;
  loc.column = rr.start.column;
  loc.end_line = rr.end.line;
  loc.end_column = rr.end.column;
  return loc;
}

}  // namespace detail

namespace {
CompileResult compile_loaded(CompileResult result, dsl::FileId spec, const Options& options) {
  dsl::DiagnosticEngine diagnostics;
  detail::Loaded loaded;
  detail::add_file(result.sources, diagnostics, spec, false, loaded);
  detail::load_dependencies(result.sources, diagnostics, options, loaded);
  detail::analyze(result.sources, loaded, diagnostics, options, result);
  result.diagnostics = diagnostics.take();
  dsl::sort_by_location(result.diagnostics);
  if (dsl::has_errors(result.diagnostics)) result.program.reset();
  return result;
}
}  // namespace

CompileResult compile_file(const std::string& path, const Options& options) {
  CompileResult result;
  result.sources.set_unsaved(options.unsaved_files);
  std::string error;
  auto id = result.sources.load_file(path, error);
  if (!id) {
    dsl::Diagnostic d;
    d.severity = dsl::Severity::Error;
    d.code = dsl::info(dsl::DiagKind::SpecNotReadable).code;
    d.message = error;
    result.diagnostics.push_back(std::move(d));
    return result;
  }
  return compile_loaded(std::move(result), *id, options);
}

CompileResult compile_source(const std::string& name, const std::string& text,
                             const Options& options) {
  CompileResult result;
  result.sources.set_unsaved(options.unsaved_files);
  const dsl::FileId id = result.sources.add_buffer(name, text);
  return compile_loaded(std::move(result), id, options);
}

}  // namespace mmca::compiler
