#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "mmca/dsl/source_manager.hpp"

using namespace mmca::dsl;

TEST_CASE("line and column of offsets with LF, CRLF, CR and no final newline", "[source]") {
  SourceManager sm;
  // Lines: "ab" (LF), "cd" (CRLF), "e" (CR), "fgh" (no newline).
  const FileId f = sm.add_buffer("t.mmca", "ab\ncd\r\ne\rfgh");
  CHECK(sm.line_count(f) == 4);
  CHECK(sm.line_col(f, 0) == LineCol{1, 1});
  CHECK(sm.line_col(f, 1) == LineCol{1, 2});
  CHECK(sm.line_col(f, 3) == LineCol{2, 1});
  CHECK(sm.line_col(f, 4) == LineCol{2, 2});
  CHECK(sm.line_col(f, 7) == LineCol{3, 1});
  CHECK(sm.line_col(f, 9) == LineCol{4, 1});
  CHECK(sm.line_col(f, 11) == LineCol{4, 3});
  CHECK(sm.line_col(f, 12) == LineCol{4, 4});    // end of file
  CHECK(sm.line_col(f, 1000) == LineCol{4, 4});  // clamped
  CHECK(sm.line_text(f, 1) == "ab");
  CHECK(sm.line_text(f, 2) == "cd");  // no '\r'
  CHECK(sm.line_text(f, 3) == "e");
  CHECK(sm.line_text(f, 4) == "fgh");
  CHECK(sm.line_text(f, 5).empty());
}

TEST_CASE("columns count code points, a tab is one column", "[source]") {
  SourceManager sm;
  const FileId f = sm.add_buffer("u.mmca", "\tx = \"\xC3\xA9t\xC3\xA9\"; y");
  // Bytes: tab 0, x 1, " 5, two 2-byte e-acute at 6 and 9: 'y' is byte 14 but column 13.
  CHECK(sm.line_col(f, 1) == LineCol{1, 2});
  const auto y = static_cast<std::uint32_t>(std::string_view(sm.text(f)).find('y'));
  CHECK(y == 14);
  CHECK(sm.line_col(f, y) == LineCol{1, 13});
}

TEST_CASE("resolve gives an inclusive end and range_from_line_col inverts it", "[source]") {
  SourceManager sm;
  const FileId f = sm.add_buffer("r.mmca", "BEGIN\n  NAME = Approach;\nEND\n");
  const SourceRange r{f, 15, 23};  // "Approach"
  CHECK(sm.text(r) == "Approach");
  const ResolvedRange rr = sm.resolve(r);
  CHECK(rr.start == LineCol{2, 10});
  CHECK(rr.end == LineCol{2, 17});
  auto back = sm.range_from_line_col(f, 2, 10, 2, 17);
  REQUIRE(back);
  CHECK(*back == r);
  // An empty range resolves to a point.
  CHECK(sm.resolve({f, 15, 15}).end == LineCol{2, 10});
  CHECK_FALSE(sm.range_from_line_col(7, 1, 1, 1, 1));
}

TEST_CASE("load_file reads once, reports a missing file with its reason", "[source]") {
  SourceManager sm;
  std::string error;
  CHECK_FALSE(sm.load_file("/nonexistent/dir/x.mmca", error));
  CHECK(error.find("/nonexistent/dir/x.mmca") != std::string::npos);
  CHECK(error.find("No such file") != std::string::npos);

  const std::string path = std::string(MMCA_BINARY_DIR) + "/sm_test_file.mmca";
  {
    std::ofstream out(path, std::ios::binary);
    out << "INITNODE = A;\r\n";
  }
  auto a = sm.load_file(path, error);
  REQUIRE(a);
  auto b = sm.load_file(path, error);
  REQUIRE(b);
  CHECK(*a == *b);
  CHECK(sm.file_count() == 1);
  CHECK(sm.text(*a) == "INITNODE = A;\r\n");
  CHECK(sm.find_file(path) == a);
  std::remove(path.c_str());
}

TEST_CASE("text views stay valid when the manager grows or moves", "[source]") {
  SourceManager sm;
  const FileId f = sm.add_buffer("a", "hello");
  const std::string_view v = sm.text(f);
  for (int i = 0; i < 100; ++i) sm.add_buffer("b" + std::to_string(i), std::string(100, 'x'));
  SourceManager moved = std::move(sm);
  CHECK(v == "hello");
  CHECK(moved.text(f).data() == v.data());
}
