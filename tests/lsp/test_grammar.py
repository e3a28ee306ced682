"""The TextMate grammar of editors/vscode on every shipped .mmca file (ctest: lsp:grammar).

A small TextMate engine (match rules with captures, includes, first-earliest-match wins, as
TextMate does) tokenizes each line; a character scanner written independently of the grammar's
regexes says what every character is (comment, string, number, keyword, identifier), with the
keyword list read from the compiler's lexer (dsl/src/lexer.cpp). Every keyword must be scoped as
one, no other identifier may be, comments and strings and numbers must get their scopes.
Usage: test_grammar.py SOURCE_DIR
"""
import glob
import json
import os
import re
import sys
import unittest

SRC = sys.argv.pop(1) if len(sys.argv) > 1 else os.environ.get("MMCA_SOURCE_DIR", ".")
VSCODE = os.path.join(SRC, "editors", "vscode")
KEYWORD_SCOPES = ("keyword.", "constant.language.", "support.type.")


def read(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()


def lexer_keywords():
    text = read(os.path.join(SRC, "dsl", "src", "lexer.cpp"))
    words = re.findall(r'\{"([A-Z]+)", TokenKind::Kw', text)
    assert len(words) > 30, "keyword table not found in lexer.cpp"
    return set(words)


class Grammar:
    def __init__(self, path):
        g = json.loads(read(path))
        self.repo = g.get("repository", {})
        self.rules = self._flatten(g["patterns"])

    def _flatten(self, patterns):
        out = []
        for p in patterns:
            if "include" in p:
                out += self._flatten([self.repo[p["include"][1:]]])
            elif "patterns" in p:
                out += self._flatten(p["patterns"])
            else:
                assert "match" in p, f"only match rules are used: {p}"
                out.append((re.compile(p["match"]), p.get("name"), p.get("captures", {})))
        return out

    def scopes(self, line):
        """One scope (or None) per character of the line."""
        scopes = [None] * len(line)
        pos = 0
        while pos < len(line):
            best = None
            for regex, name, captures in self.rules:
                m = regex.search(line, pos)
                if m and m.end() > m.start() and (best is None or m.start() < best[0].start()):
                    best = (m, name, captures)
            if best is None:
                break
            m, name, captures = best
            for i in range(m.start(), m.end()):
                scopes[i] = name
            for group, cap in captures.items():
                if m.group(int(group)) is not None:
                    for i in range(m.start(int(group)), m.end(int(group))):
                        scopes[i] = cap["name"]
            pos = m.end()
        return scopes


def scan(line, keywords):
    """(kind, start, end) for every comment, string, number, keyword and identifier: a plain
    character loop, as the compiler's lexer reads the language."""
    out, i, n = [], 0, len(line)
    while i < n:
        c = line[i]
        if c == "%":
            out.append(("comment", i, n))
            break
        if c == '"':
            j = i + 1
            while j < n and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            out.append(("string", i, min(j + 1, n)))
            i = j + 1
            continue
        if c.isalpha() or c == "_":
            j = i
            while j < n and (line[j].isalnum() or line[j] == "_"):
                j += 1
            word = line[i:j]
            out.append(("keyword" if word in keywords else "ident", i, j))
            i = j
            continue
        if c.isdigit() or (c == "." and i + 1 < n and line[i + 1].isdigit()):
            j = i
            while j < n and (line[j].isdigit() or line[j] == "."):
                j += 1
            if j < n and line[j] in "eE" and j + 1 < n and (line[j + 1].isdigit() or line[j + 1] in "+-"):
                j += 2
                while j < n and line[j].isdigit():
                    j += 1
            out.append(("number", i, j))
            i = j
            continue
        i += 1
    return out


def shipped_specs():
    files = []
    for pattern in ("examples/**/*.mmca", "robots/lib/*.mmca", "tests/compiler/golden/**/*.mmca"):
        files += glob.glob(os.path.join(SRC, pattern), recursive=True)
    # lex_errors.mmca is malformed on purpose (numbers such as `1e+`): not a highlighting case.
    return sorted(f for f in files if not f.endswith("lex_errors.mmca"))


class GrammarTest(unittest.TestCase):
    def test_package_json_names_existing_files(self):
        pkg = json.loads(read(os.path.join(VSCODE, "package.json")))
        lang = pkg["contributes"]["languages"][0]
        self.assertEqual(lang["extensions"], [".mmca"])
        self.assertTrue(os.path.isfile(os.path.join(VSCODE, lang["configuration"])))
        gram = pkg["contributes"]["grammars"][0]
        self.assertTrue(os.path.isfile(os.path.join(VSCODE, gram["path"])))
        self.assertEqual(json.loads(read(os.path.join(VSCODE, gram["path"])))["scopeName"], gram["scopeName"])
        self.assertTrue(os.path.isfile(os.path.join(VSCODE, pkg["main"])))
        conf = json.loads(read(os.path.join(VSCODE, lang["configuration"])))
        self.assertEqual(conf["comments"]["lineComment"], "%")
        self.assertIn("lsp", read(os.path.join(VSCODE, pkg["main"])))

    def test_highlighting_of_every_shipped_spec(self):
        keywords = lexer_keywords()
        grammar = Grammar(os.path.join(VSCODE, "syntaxes", "mmca.tmLanguage.json"))
        files = shipped_specs()
        self.assertGreaterEqual(len(files), 5)
        counts = {"comment": 0, "string": 0, "number": 0, "keyword": 0, "ident": 0}
        for path in files:
            for lineno, line in enumerate(read(path).split("\n"), 1):
                scopes = grammar.scopes(line)
                for kind, start, end in scan(line, keywords):
                    where = f"{os.path.relpath(path, SRC)}:{lineno}:{start + 1}: {line[start:end]!r}"
                    got = set(scopes[start:end])
                    counts[kind] += 1
                    if kind == "comment":
                        self.assertEqual(got, {"comment.line.percentage.mmca"}, where)
                    elif kind == "string":
                        self.assertEqual(got, {"string.quoted.double.mmca"}, where)
                    elif kind == "number":
                        self.assertEqual(got, {"constant.numeric.mmca"}, where)
                    elif kind == "keyword":
                        self.assertEqual(len(got), 1, where)
                        self.assertTrue(next(iter(got)) and next(iter(got)).startswith(KEYWORD_SCOPES), f"{where}: {got}")
                    else:
                        scope = next(iter(got)) if len(got) == 1 else None
                        self.assertFalse(scope and scope.startswith(KEYWORD_SCOPES), f"{where}: {got}")
        for kind in ("comment", "number", "keyword", "ident"):
            self.assertGreater(counts[kind], 10, kind)


if __name__ == "__main__":
    unittest.main()
