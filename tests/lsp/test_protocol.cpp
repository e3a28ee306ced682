// The wire helpers against values computed by hand.
#include <catch2/catch.hpp>

#include <sstream>

#include "mmca/lsp/server.hpp"

using namespace mmca::lsp;

TEST_CASE("framing: Content-Length messages in, the same out", "[protocol]") {
  std::istringstream in(
      "Content-Length: 7\r\n\r\n{\"a\":1}content-length: 2\r\nContent-Type: x\r\n\r\n[]");
  std::string error;
  auto a = read_message(in, error);
  REQUIRE(a);
  CHECK(*a == "{\"a\":1}");
  auto b = read_message(in, error);  // header names are case-insensitive; other headers ignored
  REQUIRE(b);
  CHECK(*b == "[]");
  CHECK_FALSE(read_message(in, error));
  CHECK(error.empty());  // a clean end of input
  std::ostringstream out;
  write_message(out, nlohmann::json{{"é", 1}});
  CHECK(out.str() == "Content-Length: 8\r\n\r\n{\"é\":1}");  // bytes, not characters
}

TEST_CASE("framing errors are reported, not guessed past", "[protocol]") {
  std::string error;
  std::istringstream no_length("Content-Type: x\r\n\r\n{}");
  CHECK_FALSE(read_message(no_length, error));
  CHECK(error.find("Content-Length") != std::string::npos);
  std::istringstream bad("Content-Length: -3\r\n\r\n");
  CHECK_FALSE(read_message(bad, error));
  CHECK(error.find("bad Content-Length") != std::string::npos);
  std::istringstream short_body("Content-Length: 10\r\n\r\n{}");
  CHECK_FALSE(read_message(short_body, error));
  CHECK(error.find("2 of 10 bytes") != std::string::npos);
}

TEST_CASE("file URIs: percent-decoding and encoding", "[protocol]") {
  CHECK(uri_to_path("file:///home/a%20b/door.mmca") == "/home/a b/door.mmca");
  CHECK(uri_to_path("file://localhost/x.mmca") == "/x.mmca");
  CHECK_FALSE(uri_to_path("untitled:Untitled-1"));
  CHECK_FALSE(uri_to_path("file://otherhost/x"));
  CHECK(path_to_uri("/home/a b/d#1.mmca") == "file:///home/a%20b/d%231.mmca");
  CHECK(uri_to_path(path_to_uri("/t/ü €/x.mmca")) == "/t/ü €/x.mmca");
}

TEST_CASE("positions count UTF-16 code units (or bytes when negotiated)", "[protocol]") {
  // "é" is 2 bytes, 1 unit; "€" 3 bytes, 1 unit; "😀" 4 bytes, 2 units (a surrogate pair).
  const std::string text = "ab\r\né€😀x\nlast";
  const auto x = static_cast<std::uint32_t>(text.find('x'));
  CHECK(offset_to_position(text, x, false) == nlohmann::json{{"line", 1}, {"character", 4}});
  CHECK(offset_to_position(text, x, true) == nlohmann::json{{"line", 1}, {"character", 9}});
  CHECK(position_to_offset(text, 1, 4, false) == x);
  CHECK(position_to_offset(text, 1, 9, true) == x);
  CHECK(position_to_offset(text, 2, 0, false) == text.find("last"));
  CHECK(position_to_offset(text, 0, 99, false) == 2);  // clamped to the end of line 0
  CHECK(position_to_offset(text, 9, 0, false) == text.size());
  CHECK(offset_to_position("a\rb", 2, false) == nlohmann::json{{"line", 1}, {"character", 0}});
}
