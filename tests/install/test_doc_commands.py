"""The commands that README.md and the docs show must run (issue 28): every line of a ```sh block
that calls `flexkane` either runs (in order, in a scratch directory holding scenes/, with the
build's flexkane; exit 0 expected) or, as a synopsis with placeholders (SCENE.toml, DIR, [...],
a|b), names only subcommands and flags that `flexkane SUBCOMMAND --help` lists. `scripts/*.sh`
lines name executable scripts. Links to files of the repository resolve.

    test_doc_commands.py SOURCE_DIR FLEXKANE_EXE
"""
import os
import re
import shlex
import subprocess
import sys
import tempfile

SOURCE, EXE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
PAGES = ["README.md"] + [os.path.join("docs", p) for p in ("cli.md", "scenes.md", "results.md", "testing.md")]
# Commands a test runs would take minutes (the paper, sweeps, benchmarks): their flags are checked.
SLOW = {"paper", "stability", "bench"}
PLACEHOLDER = re.compile(r"\[|\||\.\.\.|\b(SCENE|DIR|RUN_DIR|N|X|M|K/N|F|PREFIX)\b")

failures = []
ran = checked = 0


def help_text(words):
    p = subprocess.run([EXE, *words, "--help"], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def commands(text):
    """(line, command) of every ```sh block line, continuation lines joined, comments dropped."""
    for block in re.findall(r"^```(?:sh|bash)\n(.*?)^```", text, re.S | re.M):
        joined = block.replace("\\\n", " ")
        for line in joined.split("\n"):
            command = re.sub(r"(^|\s)#.*$", "", line).strip()
            if command:
                yield line.strip(), command


with tempfile.TemporaryDirectory() as work:
    os.symlink(os.path.join(SOURCE, "scenes"), os.path.join(work, "scenes"))
    env = dict(os.environ, FLEXKANE_CACHE_DIR=os.path.join(work, "cache"))
    for page in PAGES:
        text = open(os.path.join(SOURCE, page), encoding="utf-8").read()
        for target in re.findall(r"\]\(([^)\s#]+)(?:#[^)]*)?\)", text):
            if not re.match(r"https?:", target) and not os.path.exists(os.path.join(SOURCE, os.path.dirname(page), target)):
                failures.append(f"{page}: link to {target} does not resolve")
        for line, command in commands(text):
            words = shlex.split(command)
            if words[0].startswith("scripts/"):
                checked += 1
                if not os.access(os.path.join(SOURCE, words[0]), os.X_OK):
                    failures.append(f"{page}: {words[0]} is not an executable script")
                continue
            if words[0] != "flexkane":
                continue
            sub = words[1:2]
            if len(words) > 2 and re.fullmatch(r"[a-z]+", words[2]) and help_text(words[1:3])[0] == 0:
                sub = words[1:3]  # a subcommand's subcommand: bench runs, stability merge
            code, help_out = help_text(sub)
            if code != 0:
                failures.append(f"{page}: `flexkane {' '.join(sub)}` is no subcommand ({line})")
                continue
            for flag in re.findall(r"(?<![\w-])--[a-z][a-z-]*", command):
                if flag not in help_out:
                    failures.append(f"{page}: {flag} is not a flag of `flexkane {' '.join(sub)}` ({line})")
            checked += 1
            if PLACEHOLDER.search(command) or (sub and sub[0] in SLOW):
                continue
            p = subprocess.run([EXE, *words[1:]], cwd=work, env=env, capture_output=True, text=True, timeout=600)
            ran += 1
            if p.returncode != 0:
                failures.append(f"{page}: `{command}` exited {p.returncode}: {p.stderr.strip()[-300:]}")

print(f"doc commands: {checked} checked against --help, {ran} run, {len(failures)} failed")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
