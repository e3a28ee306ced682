#!/usr/bin/env python3
"""Function and file lengths of the tree's C++ sources: the house rule's numbers, measured.

The rule (docs/development.md): functions rarely over ~80 lines, files rarely over ~600. This
prints every function body longer than --min lines and every file longer than --file-min lines,
longest first, with a summary (count over each limit, the longest).

Functions are found by brace matching on the source with comments, strings and character
literals blanked out: a `{` opens a function body when the text before it (back to the previous
`;`, `{` or `}`) is a declarator — it has a parameter list `( … )` followed only by qualifiers
(const, noexcept, override, final, -> type, a constructor's initialiser list, requires …), and it
does not start with a control keyword (if, for, while, switch, catch) or an `=` (a lambda or
an initialiser). Lambdas and local classes are counted inside their enclosing function. The
length is the number of lines from the line of the declarator's name to the closing brace,
as a reader sees it. Class, struct, union, enum and namespace bodies are walked into.

Usage: scripts/function_lengths.py [--min N] [--file-min N] [--format text|json] [PATH...]
  PATH: files or folders (default: the tree's component folders, without third-party code).
Exit 0 always (it measures; it does not gate).
"""
import argparse
import json
import os
import re
import sys

COMPONENTS = ["dsl", "compiler", "robots", "runtime", "plot", "analysis", "simulation",
              "hardware", "report", "tools", "lsp", "python", "tests", "bench"]
SOURCE = re.compile(r"\.(cpp|hpp|h|cc)$")
CONTROL = re.compile(r"^(if|for|while|switch|catch|do|else|return|case)\b")
TAIL = re.compile(r"^\s*(const|noexcept(\s*\([^()]*\))?|override|final|mutable|&&?|"
                  r"->\s*[\w:<>,\s*&]+|requires\b.*|try)?\s*$", re.S)


def blank(text):
    """Comments, string and character literals replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def header_of(code, brace):
    """The text before code[brace] back to the previous ';', '{' or '}'."""
    j = brace - 1
    while j >= 0 and code[j] not in ";{}":
        j -= 1
    return j + 1, code[j + 1:brace]


def strip_preprocessor(code):
    return re.sub(r"(?m)^\s*#.*(\\\n.*)*$", lambda m: re.sub(r"[^\n]", " ", m.group(0)), code)


def is_function(head):
    h = head.strip()
    if not h or CONTROL.match(h) or h.startswith("=") or "(" not in h:
        return None
    if re.match(r"^(namespace|class|struct|union|enum)\b", h) or re.search(r"=\s*$", h):
        return None
    # A constructor's initialiser list: `Foo(...) : a_(x), b_{y}` — the '{' of b_{y} ends the
    # header early; such braces are only initialisers when a ':' precedes them.
    depth, close = 0, -1
    for k, ch in enumerate(h):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                close = k
                if TAIL.match(h[k + 1:]) or re.match(r"^\s*(const\s*)?(noexcept\s*)?:", h[k + 1:]):
                    break
    if close < 0:
        return None
    rest = h[close + 1:]
    if not (TAIL.match(rest) or re.match(r"^\s*(const\s*)?(noexcept\s*)?:[^:]", rest)):
        return None
    before = h[:h.find("(")].split()
    if not before:
        return None
    name = before[-1]
    if "=" in name or not re.match(r"^[~\w:<>=!+\-*/%&|^\[\]]+$", name):
        return None
    return name


def functions(path):
    text = open(path, encoding="utf-8", errors="replace").read()
    code = strip_preprocessor(blank(text))
    line_of = [0] * (len(code) + 1)
    line = 1
    for k, ch in enumerate(code):
        line_of[k] = line
        if ch == "\n":
            line += 1
    line_of[len(code)] = line
    found = []
    stack = []  # (kind, start offset, name)
    in_function = 0
    for k, ch in enumerate(code):
        if ch == "{":
            kind, name, start = "block", None, k
            if in_function == 0:
                start_off, head = header_of(code, k)
                name = is_function(head)
                if name:
                    kind = "function"
                    lead = len(head) - len(head.lstrip())
                    start = start_off + lead
                    paren = code.find("(", start)
                    start = code.rfind("\n", 0, paren) + 1 if paren >= 0 else start
            if kind == "function":
                in_function += 1
            elif in_function:
                in_function += 1
            stack.append((kind, start, name))
        elif ch == "}" and stack:
            kind, start, name = stack.pop()
            if in_function:
                in_function -= 1
            if kind == "function":
                found.append((line_of[k] - line_of[start] + 1, line_of[start], name))
    return found, text.count("\n") + (0 if text.endswith("\n") else 1)


def sources(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, dirs, files in os.walk(p):
            dirs[:] = sorted(d for d in dirs if not d.startswith(("build", ".", "third_party")))
            for f in sorted(files):
                if SOURCE.search(f):
                    yield os.path.join(root, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--min", type=int, default=80, help="list functions longer than this")
    ap.add_argument("--file-min", type=int, default=600, help="list files longer than this")
    ap.add_argument("--format", choices=["text", "json"], default="text")
    ap.add_argument("paths", nargs="*")
    args = ap.parse_args()
    paths = args.paths or [c for c in COMPONENTS if os.path.isdir(c)]
    funcs, files = [], []
    for path in sources(paths):
        found, lines = functions(path)
        files.append((lines, path))
        funcs += [(n, path, line, name) for n, line, name in found]
    funcs.sort(key=lambda f: (-f[0], f[1], f[2]))
    files.sort(key=lambda f: (-f[0], f[1]))
    long_funcs = [f for f in funcs if f[0] > args.min]
    long_files = [f for f in files if f[0] > args.file_min]
    if args.format == "json":
        json.dump({"functions": len(funcs), "files": len(files),
                   "long_functions": [{"lines": n, "file": p, "line": l, "name": name}
                                      for n, p, l, name in long_funcs],
                   "long_files": [{"lines": n, "file": p} for n, p in long_files]},
                  sys.stdout, indent=1)
        print()
        return 0
    print(f"{len(funcs)} functions in {len(files)} files")
    print(f"functions over {args.min} lines: {len(long_funcs)}")
    for n, p, l, name in long_funcs:
        print(f"  {n:5d}  {p}:{l}  {name}")
    print(f"files over {args.file_min} lines: {len(long_files)}")
    for n, p in long_files:
        print(f"  {n:5d}  {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
