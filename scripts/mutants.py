#!/usr/bin/python3
"""The mutant list of scripts/mutate.sh: reads scripts/mutants.toml, checks and applies mutants.

Commands (run from the repository root; scripts/mutate.sh is the one that calls them):
  check                       every entry complete, ids unique; exit 1 if not
  tsv                         one line per mutant: id, file, state, tests, explained (0; 1: `why`, an
                              equivalent mutant; 2: `gap`, a known survivor), description
                              (state: ok, stale = the snippet no longer occurs, ambiguous = it occurs
                              more than once)
  apply ID                    replaces the snippet in the file in place; exit 3 if stale, 4 if ambiguous
  targets BUILD_DIR REGEX     the build targets behind the ctest entries that REGEX selects (test
                              executables, and granwave, which the CLI, MPI and python tests start)
  count BUILD_DIR REGEX       how many ctest entries REGEX selects
  field ID NAME               one field of a mutant (e.g. why)
"""
import json
import os
import re
import subprocess
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIST = os.path.join(ROOT, "scripts", "mutants.toml")
REQUIRED = ("id", "file", "original", "mutant", "tests", "description")


def load():
    with open(LIST, "rb") as f:
        data = tomllib.load(f)
    return data.get("mutant", [])


def state(m):
    path = os.path.join(ROOT, m["file"])
    if not os.path.exists(path):
        return "stale"
    with open(path, encoding="utf-8") as f:
        n = f.read().count(m["original"])
    return "ok" if n == 1 else ("stale" if n == 0 else "ambiguous")


def find(mutants, ident):
    for m in mutants:
        if m["id"] == ident:
            return m
    sys.exit(f"mutants.py: no mutant '{ident}' in {LIST}")


def ctest_tests(build):
    out = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout).get("tests", [])


def selected(build, regex):
    # ctest's -R is a search with its own regular expressions; Python's agree for the plain
    # alternations used in mutants.toml.
    pattern = re.compile(regex)
    return [t for t in ctest_tests(build) if pattern.search(t["name"])]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    cmd, args = sys.argv[1], sys.argv[2:]
    mutants = load()
    if cmd == "check":
        ok = True
        seen = set()
        for k, m in enumerate(mutants):
            missing = [r for r in REQUIRED if not str(m.get(r, "")).strip()]
            if missing:
                print(f"mutant #{k} ({m.get('id', '?')}): missing {', '.join(missing)}")
                ok = False
            if m.get("id") in seen:
                print(f"mutant {m['id']}: id used twice")
                ok = False
            seen.add(m.get("id"))
            if m.get("original") == m.get("mutant"):
                print(f"mutant {m.get('id')}: the replacement is the original")
                ok = False
            if any(c in str(m.get("id", "")) for c in " \t\n"):
                print(f"mutant {m.get('id')}: ids have no blanks")
                ok = False
        sys.exit(0 if ok else 1)
    if cmd == "tsv":
        for m in mutants:
            desc = " ".join(m["description"].split())
            explained = "1" if m.get("why") else ("2" if m.get("gap") else "0")
            print("\t".join([m["id"], m["file"], state(m), m["tests"], explained, desc]))
        return
    if cmd == "apply":
        m = find(mutants, args[0])
        s = state(m)
        if s != "ok":
            sys.exit(3 if s == "stale" else 4)
        path = os.path.join(ROOT, m["file"])
        with open(path, encoding="utf-8") as f:
            text = f.read()
        with open(path, "w", encoding="utf-8") as f:
            f.write(text.replace(m["original"], m["mutant"], 1))
        return
    if cmd == "field":
        m = find(mutants, args[0])
        print(" ".join(str(m.get(args[1], "")).split()))
        return
    if cmd in ("targets", "count"):
        build, regex = args
        tests = selected(build, regex)
        if cmd == "count":
            print(len(tests))
            return
        targets = {"granwave"}
        for t in tests:
            for word in t.get("command", []):
                name = os.path.basename(word)
                if name.startswith("test_") and os.path.isabs(word) and "." not in name:
                    targets.add(name)
            if t.get("name", "").startswith("python."):  # the module's tests import the extension
                targets.add("_granwave")
        print(" ".join(sorted(targets)))
        return
    sys.exit(f"mutants.py: unknown command '{cmd}'\n{__doc__}")


if __name__ == "__main__":
    main()
