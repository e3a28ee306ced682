// Library lookup: INTERFACE = X loads X.mmca from --lib DIRs, then MMCA_PATH, then the robot
// library; IMPORT is relative to the importing file; a missing library lists every place searched.
#include <catch2/catch.hpp>

#include <cstdlib>

#include "mmca/compiler/compiler.hpp"
#include "test_util.hpp"

using namespace mmca;
namespace fs = std::filesystem;

namespace {
// A library X.mmca whose channel rate tells which copy was loaded.
void make_lib(const fs::path& dir, double rate) {
  test::write_file(dir / "Xface.mmca", "INTERFACE Xface CHANNEL a[1] : rad RATE " +
                                           std::to_string(rate) +
                                           " Hz; END\nPRIMITIVE Wait EVENT Done; END\n");
}
const char* kSpec =
    "INTERFACE = Xface;\nINITNODE = W;\nBEGIN NAME = W; TYPE = Wait; TRANSITION[Done] = End; "
    "END\n";

struct EnvGuard {
  explicit EnvGuard(const std::string& value) { setenv("MMCA_PATH", value.c_str(), 1); }
  ~EnvGuard() { unsetenv("MMCA_PATH"); }
};
}  // namespace

TEST_CASE("lookup order: --lib DIRs in order, then MMCA_PATH, then the robot library", "[lookup]") {
  const fs::path root = test::scratch("lookup");
  make_lib(root / "a", 1);
  make_lib(root / "b", 2);
  make_lib(root / "c", 3);
  auto rate = [](const compiler::CompileResult& r) {
    REQUIRE(r.program);
    return r.program->interface.channels.at(0).rate_hz;
  };
  EnvGuard env((root / "empty").string() + ":" + (root / "c").string());
  compiler::Options o;
  o.lib_dirs = {(root / "b").string(), (root / "a").string()};
  CHECK(rate(compiler::compile_source("s.mmca", kSpec, o)) == 2);
  o.lib_dirs = {(root / "a").string()};
  CHECK(rate(compiler::compile_source("s.mmca", kSpec, o)) == 1);
  o.lib_dirs.clear();
  CHECK(rate(compiler::compile_source("s.mmca", kSpec, o)) == 3);  // MMCA_PATH's second entry
  o.use_mmca_path = false;
  auto r = compiler::compile_source("s.mmca", kSpec, o);
  CHECK_FALSE(r.program);
  REQUIRE_FALSE(r.diagnostics.empty());
  CHECK(r.diagnostics[0].code == "E0301");
}

TEST_CASE("the robot library is found with no flag and no MMCA_PATH", "[lookup]") {
  compiler::Options o;
  o.use_mmca_path = false;
  auto r = compiler::compile_source(
      "s.mmca",
      "INTERFACE = Puma560_XR4000; INITNODE = P; BEGIN NAME = P; TYPE = Follow_Arc; "
      "Angle = 10; TRANSITION[Ready] = End; END",
      o);
  CHECK(r.program);
}

TEST_CASE("a missing interface library lists every place searched", "[lookup]") {
  const fs::path root = test::scratch("missing");
  EnvGuard env((root / "env1").string() + "::" + (root / "env2").string());
  compiler::Options o;
  o.lib_dirs = {(root / "lib1").string()};
  auto r = compiler::compile_source("s.mmca", "INTERFACE = Nowhere;", o);
  REQUIRE(r.diagnostics.size() == 1);
  const auto& d = r.diagnostics[0];
  CHECK(d.code == "E0301");
  std::vector<std::string> searched = d.extra.at("searched");
  REQUIRE(searched.size() == 4);  // lib1, env1, env2 (the empty entry skipped), robot lib
  CHECK(searched[0] == (root / "lib1" / "Nowhere.mmca").string());
  CHECK(searched[1] == (root / "env1" / "Nowhere.mmca").string());
  CHECK(searched[2] == (root / "env2" / "Nowhere.mmca").string());
  CHECK(searched[3].find("robots/lib/Nowhere.mmca") != std::string::npos);
  int notes_with_paths = 0;
  for (const auto& n : d.notes)
    for (const auto& s : searched)
      if (n.message == "searched " + s) ++notes_with_paths;
  CHECK(notes_with_paths == 4);
}

TEST_CASE("IMPORT is relative to the importing file, each file is loaded once", "[lookup]") {
  const fs::path root = test::scratch("import");
  test::write_file(root / "spec" / "main.mmca",
                   "IMPORT \"../libs/a.mmca\";\nIMPORT \"../libs/b.mmca\";\n"
                   "INTERFACE = Local; INITNODE = N;\n"
                   "BEGIN NAME = N; TYPE = FromB; TRANSITION[Done] = End; END\n");
  test::write_file(root / "libs" / "a.mmca",
                   "IMPORT \"b.mmca\";\nINTERFACE Local CHANNEL a[1] : m RATE 5 Hz; END\n");
  test::write_file(root / "libs" / "b.mmca",
                   "IMPORT \"a.mmca\";  % a cycle is fine\nPRIMITIVE FromB EVENT Done; END\n");
  compiler::Options o;
  o.use_mmca_path = false;
  o.use_robot_lib = false;
  auto r = compiler::compile_file((root / "spec" / "main.mmca").string(), o);
  INFO(dsl::render_text(r.diagnostics, r.sources));
  REQUIRE(r.program);
  CHECK(r.program->files.size() == 3);  // main, a, b: each once
  CHECK(r.program->interface.channels[0].rate_hz == 5);
}

TEST_CASE("an interface declared in the spec itself needs no library", "[lookup]") {
  compiler::Options o;
  o.use_mmca_path = false;
  o.use_robot_lib = false;
  auto r = compiler::compile_source(
      "s.mmca",
      "INTERFACE Here CHANNEL a[2] : [m, rad] RATE 20 Hz; END\nPRIMITIVE P EVENT E; END\n"
      "INTERFACE = Here; INITNODE = A; BEGIN NAME = A; TYPE = P; TRANSITION[E] = End; END\n",
      o);
  CHECK(r.program);
  CHECK(r.program->files.size() == 1);
}
