// The certificate: its IR hash against coreutils' sha256sum of the canonical IR JSON (an
// independent SHA-256), stability under moving the spec, sensitivity to a changed parameter,
// the JSON form and its errors.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mmca/analysis/certificate.hpp"
#include "mmca/ir/ir_json.hpp"
#include "support.hpp"

using namespace mmca;

namespace {
ir::Program compile(const std::filesystem::path& spec, const std::filesystem::path& out) {
  const std::string cmd = std::string(MMCA_EXE) + " compile " + spec.string() + " -o " +
                          out.string() + " >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return ir::read_ir_file(out.string());
}

std::string sha256sum(const std::filesystem::path& file) {
  const std::string cmd = "sha256sum " + file.string();
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[65] = {};
  REQUIRE(std::fread(buf, 1, 64, p) == 64);
  pclose(p);
  return buf;
}

const std::filesystem::path kStay = std::filesystem::path(MMCA_SOURCE_DIR) / "examples/stay";
}  // namespace

TEST_CASE("certificate: the IR hash is SHA-256 of the canonical IR JSON", "[certificate]") {
  const auto dir = hardware::test::scratch("cert_hash");
  const ir::Program p = compile(kStay / "stay.mmca", dir / "stay.ir.json");
  nlohmann::json j = ir::to_json(p);
  for (auto& f : j["files"]) f = std::filesystem::path(f.get<std::string>()).filename().string();
  std::ofstream(dir / "canonical.json") << j.dump();
  CHECK(analysis::to_hex(analysis::ir_content_hash(p)) == sha256sum(dir / "canonical.json"));
}

TEST_CASE("certificate: moving the spec keeps the hash, changing a parameter changes it",
          "[certificate]") {
  const auto dir = hardware::test::scratch("cert_move");
  const ir::Program here = compile(kStay / "stay.mmca", dir / "a.ir.json");
  std::filesystem::create_directories(dir / "elsewhere");
  for (const char* f : {"stay.mmca", "stay_lib.mmca"})
    std::filesystem::copy_file(kStay / f, dir / "elsewhere" / f);
  const ir::Program moved = compile(dir / "elsewhere/stay.mmca", dir / "b.ir.json");
  CHECK(analysis::ir_content_hash(here) == analysis::ir_content_hash(moved));

  ir::Program changed = here;
  REQUIRE_FALSE(changed.nodes.empty());
  changed.nodes[0].name += "2";
  CHECK(analysis::ir_content_hash(changed) != analysis::ir_content_hash(here));
  // One bit of one number: the shortest round-trip dump tells them apart.
  ir::Program nudged = here;
  REQUIRE_FALSE(nudged.interface.channels.empty());
  auto& v = nudged.interface.channels[0].rate_hz;
  v = std::nextafter(v, 1e300);
  CHECK(analysis::ir_content_hash(nudged) != analysis::ir_content_hash(here));
}

TEST_CASE("certificate: JSON round trip, mismatch reasons and malformed files", "[certificate]") {
  const auto dir = hardware::test::scratch("cert_json");
  const ir::Program p = compile(kStay / "stay.mmca", dir / "stay.ir.json");
  analysis::Certificate c;
  c.ir_sha256 = analysis::to_hex(analysis::ir_content_hash(p));
  c.tool_version = "0.1.0";
  c.spec = "stay.mmca";
  c.gate = "passed";
  c.passes = {"discrete", "guards"};
  c.properties = {{"SAFE \"x\"", "passed", "guards"}};
  const analysis::Certificate back =
      analysis::certificate_from_json(analysis::certificate_to_json(c));
  CHECK(back.ir_sha256 == c.ir_sha256);
  CHECK(back.passes == c.passes);
  CHECK(back.properties.size() == 1);
  CHECK(analysis::certificate_mismatch(back, p).empty());

  ir::Program other = p;
  other.nodes[0].name = "Other";
  CHECK_THAT(analysis::certificate_mismatch(back, other), Catch::Contains("re-run mmca verify"));
  analysis::Certificate failed = c;
  failed.gate = "failed";
  CHECK_THAT(analysis::certificate_mismatch(failed, p), Catch::Contains("not passed"));

  std::ofstream(dir / "bad.json") << R"({"format": "mmca-certificate", "version": 1})";
  CHECK_THROWS_WITH(analysis::read_certificate((dir / "bad.json").string()),
                    Catch::Contains("bad.json") && Catch::Contains("ir_sha256"));
  std::ofstream(dir / "notjson.json") << "{";
  CHECK_THROWS_WITH(analysis::read_certificate((dir / "notjson.json").string()),
                    Catch::Contains("not JSON"));
  CHECK_THROWS_AS(analysis::sha256_from_hex(std::string(64, 'g')), analysis::CertificateError);
  CHECK_THROWS_AS(analysis::read_certificate((dir / "missing.json").string()),
                  analysis::CertificateError);
}
