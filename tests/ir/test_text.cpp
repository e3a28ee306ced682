#include <catch2/catch.hpp>

#include "mmca/ir/text.hpp"

using mmca::ir::xml_escape;

TEST_CASE("xml_escape: the five entities, and forbidden control characters as spaces", "[text]") {
  CHECK(xml_escape("a<b>&\"'") == "a&lt;b&gt;&amp;&quot;&apos;");
  CHECK(xml_escape("plain Node_1 = 0.5") == "plain Node_1 = 0.5");
  CHECK(xml_escape(std::string("x\x01y\tz\n", 6)) == "x y\tz\n");
  CHECK(xml_escape(std::string("a\0b", 3)) == "a b");  // NUL is forbidden too
  CHECK(xml_escape("&amp;") == "&amp;amp;");           // escaping is not idempotent: escape once
  CHECK(xml_escape("") == "");
}
