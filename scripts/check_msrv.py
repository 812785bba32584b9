#!/usr/bin/env python3
"""Check that Cargo.toml's rust-version is true: at least every resolved dependency's own
declared minimum (their `rust-version`), and no newer than the toolchain that builds.

Usage: python3 scripts/check_msrv.py   (from the repository root; runs `cargo metadata`)
Exit 1 with one line per problem when the stated version is too low or too high.
"""
import json
import subprocess
import sys


def version(text):
    parts = [int(p) for p in text.split(".")[:3]]
    return tuple(parts + [0] * (3 - len(parts)))


def main():
    host = subprocess.run(["rustc", "-vV"], capture_output=True, text=True, check=True).stdout
    triple = next(l.split(": ")[1] for l in host.splitlines() if l.startswith("host: "))
    rustc = next(l.split(": ")[1] for l in host.splitlines() if l.startswith("release: "))
    meta = json.loads(subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked", "--filter-platform", triple],
        capture_output=True, text=True, check=True).stdout)
    packages = {p["id"]: p for p in meta["packages"]}
    root = meta["resolve"]["root"]
    ours = packages[root]
    stated = ours.get("rust_version")
    if not stated:
        print("Cargo.toml: [package] rust-version is not set")
        return 1
    # Every package reachable from the root through the resolved graph (normal, build
    # and dev dependencies: what `cargo test` builds).
    nodes = {n["id"]: n for n in meta["resolve"]["nodes"]}
    seen, todo = set(), [root]
    while todo:
        i = todo.pop()
        if i in seen:
            continue
        seen.add(i)
        todo.extend(d["pkg"] for d in nodes[i]["deps"])
    needs = sorted(
        ((version(packages[i]["rust_version"]), packages[i]["name"], packages[i]["version"])
         for i in seen if i != root and packages[i].get("rust_version")),
        reverse=True)
    problems = []
    if needs and needs[0][0] > version(stated):
        top = [f"{n} {v} needs {'.'.join(map(str, r))}" for r, n, v in needs[:5] if r > version(stated)]
        problems.append(
            f"Cargo.toml: rust-version = \"{stated}\" is below what the dependencies need "
            f"({'; '.join(top)}): raise it to {'.'.join(map(str, needs[0][0][:2]))}")
    if version(stated) > version(rustc):
        problems.append(
            f"Cargo.toml: rust-version = \"{stated}\" is newer than this toolchain's rustc {rustc}")
    for p in problems:
        print(p)
    if not problems:
        r, n, v = needs[0] if needs else ((0, 0, 0), "-", "-")
        print(f"rust-version {stated}: holds ({len(seen) - 1} dependencies; the highest minimum "
              f"is {n} {v} at {'.'.join(map(str, r))}; rustc {rustc})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
