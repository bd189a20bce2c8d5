#!/usr/bin/env python3
"""Lists the hand-written functions longer than a bound (the developers' guide: functions of
about a screen, <= ~100 lines; issue 29 Checks).

    long_functions.py [--max N] [--all] [ROOT]     exit 1 if a function not allowed is longer
    long_functions.py --self-test                  checks the scanner on small examples

Reads the hand-written C++ (.cpp .hpp .h .cc) and Python (.py) below ROOT/{runtime, generator,
python, model_id, abi}. Generated code (generated/, *.in templates) is not read. A function's
length is counted from the line of its opening brace (C++) or of its `def` (Python) to its last
line, inclusive. C++ is read by brace matching on the text with comments, strings and raw strings
blanked: a block is a function when its `{` closes a parameter list `)` (after const, noexcept,
override, a trailing return type or a constructor's initializer list) at namespace or class
depth; lambdas and local classes count in the function that holds them. Python is read by `ast`.

ALLOWED names the few functions that are tables or data, not logic; keep it short and say why.
"""
import ast
import os
import re
import sys

FOLDERS = ("runtime", "generator", "python", "model_id", "abi")
CXX = (".cpp", ".hpp", ".h", ".cc")
SKIP_DIRS = {"generated", "__pycache__", ".git"}

# "path:function" -> why it may be longer than the bound. Tables and generated code only.
ALLOWED = {}

KEYWORDS = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignas",
            "alignof", "noexcept", "static_assert", "requires"}


def blank(src):
    """The C++ text with comments, string/char literals and raw strings replaced by spaces
    (newlines kept, so line numbers hold)."""
    out = []
    i, n = 0, len(src)
    while i < n:
        if src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
        elif src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif re.match(r'(?:u8|[uUL])?R"', src[i:i + 4]) and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            m = re.match(r'(?:u8|[uUL])?R"([^(\s]*)\(', src[i:])
            if not m:
                out.append(src[i])
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = src.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
        elif src[i] in "\"'":
            if src[i] == "'" and i > 0 and src[i - 1].isalnum():  # a digit separator: 1'000
                out.append(" ")
                i += 1
                continue
            q, j = src[i], i + 1
            while j < n and src[j] != q and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            j = min(j + 1, n)
        else:
            out.append(src[i])
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", src[i:j]))
        i = j
    return "".join(out)


def matching_open(text, close):
    """Index of the '(' that matches the ')' at `close`, or -1."""
    depth = 0
    for k in range(close, -1, -1):
        if text[k] == ")":
            depth += 1
        elif text[k] == "(":
            depth -= 1
            if depth == 0:
                return k
    return -1


def function_name(before):
    """The name of the function whose body opens after `before`, or None when the block is not
    a function body (a control statement, a class, a namespace, an initializer)."""
    b = before.rstrip()
    while True:
        b = re.sub(r"(\s*\b(const|override|noexcept|final|mutable|volatile)\b)+$", "", b).rstrip()
        b = re.sub(r"(\s*&&?)$", "", b).rstrip()  # ref-qualifiers
        b = re.sub(r"->\s*[\w:<>,\s\*&\[\]]+$", "", b).rstrip()  # a trailing return type
        if not b.endswith(")"):
            return None
        k = matching_open(b, len(b) - 1)
        if k < 0:
            return None
        head = b[:k].rstrip()
        m = re.search(r"(operator\s*[^\s\w(]+|operator\s+\w+|~?[A-Za-z_][\w:~<>]*)\s*$", head)
        if not m:
            return None
        name = m.group(1)
        if name.split("::")[-1] in KEYWORDS:
            return None
        rest = head[:m.start()].rstrip()
        # In a constructor's initializer list `X::X(a) : b_(a), c_(a) {`, walk back to the
        # constructor's own parameter list.
        if rest.endswith(",") or (rest.endswith(":") and not rest.endswith("::")):
            b = rest[:-1]
            continue
        return name


def cxx_functions(path):
    """(length, first line, name) of every function in a C++ file."""
    text = blank(open(path, encoding="utf-8", errors="replace").read())
    stack, found = [], []
    line = 1
    last = 0
    for m in re.finditer(r"[{}]", text):
        line += text.count("\n", last, m.start())
        last = m.start()
        if m.group() == "{":
            name = None
            if not any(kind == "f" for kind, _, _ in stack):
                name = function_name(text[max(0, m.start() - 2000):m.start()])
            stack.append(("f" if name else "b", line, name))
        elif stack:
            kind, start, name = stack.pop()
            if kind == "f":
                found.append((line - start + 1, start, name))
    return found


def python_functions(path):
    tree = ast.parse(open(path, encoding="utf-8").read(), filename=path)
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                found.append((child.end_lineno - child.lineno + 1, child.lineno, prefix + child.name))
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")

    visit(tree, "")
    return found


def scan(root):
    rows = []
    for folder in FOLDERS:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, folder)):
            dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build"))
            for f in sorted(filenames):
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, root)
                if f.endswith(CXX):
                    rows += [(n, rel, line, name) for n, line, name in cxx_functions(path)]
                elif f.endswith(".py"):
                    rows += [(n, rel, line, name) for n, line, name in python_functions(path)]
    return rows


def self_test():
    """The scanner on examples whose answers are known; exit 1 if one is wrong."""
    import tempfile
    body = lambda n: "".join("  x += %d;\n" % i for i in range(n - 2))  # n lines with the braces
    cases = [
        ("a.cpp", "int f(int x) {\n" + body(101) + "  return x;\n}\n", [(102, "f")]),
        ("b.cpp", "namespace {\nint g() {\n" + body(10) + "}\n}  // namespace\n", [(10, "g")]),
        ("c.cpp", "S::S(int a)\n    : b_(a), c_(f(a)) {\n" + body(5) + "}\n", [(5, "S::S")]),
        ("d.cpp", 'void h() {\n  const char* s = "}";\n  char c = \'{\';\n  auto l = [] { return 1; };\n'
                  '  const char* r = R"x(})x";\n  if (true) {\n  }\n}\n', [(8, "h")]),
        ("e.cpp", "struct T {\n  int m() const noexcept {\n    return 1;\n  }\n  auto n() -> int {\n"
                  "    return 2;\n  }\n};\n", [(3, "m"), (3, "n")]),
        ("f.py", "def p():\n    x = 1\n    return x\n\n\nclass C:\n    def q(self):\n        pass\n",
         [(3, "p"), (2, "C.q")]),
    ]
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, src, expected in cases:
            path = os.path.join(tmp, name)
            open(path, "w").write(src)
            rows = (python_functions if name.endswith(".py") else cxx_functions)(path)
            got = [(n, fn) for n, _, fn in rows]
            if sorted(got) != sorted(expected):
                print("self-test %s: expected %s, got %s" % (name, expected, got))
                bad += 1
    print("self-test: %d of %d cases right" % (len(cases) - bad, len(cases)))
    return 1 if bad else 0


def main(argv):
    if "--self-test" in argv:
        return self_test()
    bound, show_all, root = 100, False, "."
    args = iter(argv)
    for a in args:
        if a == "--max":
            bound = int(next(args))
        elif a == "--all":
            show_all = True
        else:
            root = a
    rows = sorted(scan(root), key=lambda r: (-r[0], r[1], r[2]))
    over = [r for r in rows if r[0] > bound]
    failing = 0
    for n, rel, line, name in over if not show_all else rows:
        key = "%s:%s" % (rel, name)
        note = "  (allowed: %s)" % ALLOWED[key] if key in ALLOWED else ""
        failing += n > bound and not note
        print("%4d %s:%d %s%s" % (n, rel, line, name, note))
    print("%d functions read in %s; %d longer than %d lines, %d of them not allowed"
          % (len(rows), "/".join(FOLDERS), len(over), bound, failing))
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
