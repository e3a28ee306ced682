// A minimal XML reader for the tests: elements, attributes and text, enough to walk an SVG and
// to fail on anything that is not well formed (unbalanced tags, unquoted attributes, a bare '&'
// or '<' in text). Independent of the writer under test.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace xmltest {

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::vector<std::unique_ptr<Element>> children;
  std::string text;  // the character data directly inside, entities decoded
  const Element* parent = nullptr;

  std::string attr(const std::string& k) const {
    auto it = attrs.find(k);
    return it == attrs.end() ? "" : it->second;
  }
  bool has_class(const std::string& c) const {
    const std::string v = " " + attr("class") + " ";
    return v.find(" " + c + " ") != std::string::npos;
  }
  /// Every descendant (depth first) satisfying pred.
  template <class Pred>
  void collect(Pred pred, std::vector<const Element*>& out) const {
    for (const auto& c : children) {
      if (pred(*c)) out.push_back(c.get());
      c->collect(pred, out);
    }
  }
  std::vector<const Element*> by_class(const std::string& c) const {
    std::vector<const Element*> out;
    collect([&](const Element& e) { return e.has_class(c); }, out);
    return out;
  }
  std::vector<const Element*> by_name(const std::string& n) const {
    std::vector<const Element*> out;
    collect([&](const Element& e) { return e.name == n; }, out);
    return out;
  }
  /// The text of this element and its descendants.
  std::string all_text() const {
    std::string s = text;
    for (const auto& c : children) s += c->all_text();
    return s;
  }
};

inline std::string decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<') throw std::runtime_error("bare '<' in text");
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const auto semi = s.find(';', i);
    if (semi == std::string::npos) throw std::runtime_error("bare '&'");
    const std::string ent = s.substr(i + 1, semi - i - 1);
    static const std::map<std::string, char> kEnt = {
        {"lt", '<'}, {"gt", '>'}, {"amp", '&'}, {"quot", '"'}, {"apos", '\''}};
    auto it = kEnt.find(ent);
    if (it == kEnt.end()) throw std::runtime_error("unknown entity &" + ent + ";");
    out += it->second;
    i = semi;
  }
  return out;
}

/// Parses one document (an optional <?xml ...?> prolog, then one root element).
inline std::unique_ptr<Element> parse(const std::string& doc) {
  std::size_t i = 0;
  auto skip_ws = [&] {
    while (i < doc.size() && std::isspace(static_cast<unsigned char>(doc[i]))) ++i;
  };
  auto name_at = [&] {
    const std::size_t b = i;
    while (i < doc.size() && (std::isalnum(static_cast<unsigned char>(doc[i])) || doc[i] == '-' ||
                              doc[i] == ':' || doc[i] == '_' || doc[i] == '.'))
      ++i;
    if (b == i) throw std::runtime_error("expected a name at " + std::to_string(b));
    return doc.substr(b, i - b);
  };
  skip_ws();
  if (doc.compare(i, 5, "<?xml") == 0) i = doc.find("?>", i) + 2;
  skip_ws();
  std::unique_ptr<Element> root;
  std::vector<Element*> stack;
  while (i < doc.size()) {
    if (doc[i] != '<') {
      const std::size_t e = doc.find('<', i);
      const std::string t = doc.substr(i, e == std::string::npos ? std::string::npos : e - i);
      if (stack.empty()) {
        if (t.find_first_not_of(" \t\r\n") != std::string::npos)
          throw std::runtime_error("text outside the root");
      } else {
        stack.back()->text += decode(t);
      }
      if (e == std::string::npos) break;
      i = e;
      continue;
    }
    if (doc.compare(i, 2, "</") == 0) {
      i += 2;
      const std::string n = name_at();
      skip_ws();
      if (stack.empty() || stack.back()->name != n || doc[i] != '>')
        throw std::runtime_error("mismatched </" + n + ">");
      stack.pop_back();
      ++i;
      continue;
    }
    ++i;
    auto el = std::make_unique<Element>();
    el->name = name_at();
    for (;;) {
      skip_ws();
      if (doc.compare(i, 2, "/>") == 0 || doc[i] == '>') break;
      const std::string k = name_at();
      skip_ws();
      if (doc[i] != '=') throw std::runtime_error("attribute without value: " + k);
      ++i;
      skip_ws();
      const char q = doc[i];
      if (q != '"' && q != '\'') throw std::runtime_error("unquoted attribute " + k);
      const std::size_t e = doc.find(q, i + 1);
      if (!el->attrs.emplace(k, decode(doc.substr(i + 1, e - i - 1))).second)
        throw std::runtime_error("duplicate attribute " + k);
      i = e + 1;
    }
    const bool self_closing = doc[i] == '/';
    i += self_closing ? 2 : 1;
    Element* raw = el.get();
    if (stack.empty()) {
      if (root) throw std::runtime_error("two root elements");
      root = std::move(el);
    } else {
      el->parent = stack.back();
      stack.back()->children.push_back(std::move(el));
    }
    if (!self_closing) stack.push_back(raw);
  }
  if (!stack.empty()) throw std::runtime_error("unclosed <" + stack.back()->name + ">");
  if (!root) throw std::runtime_error("no root element");
  return root;
}

}  // namespace xmltest
