#!/usr/bin/env python3
"""Runs every snippet of README.md and docs/*.md as written (called by .ci/run after the
release build and the Python install; run it with the venv's Python).

Each document gets a fresh folder that looks like a clone's root (`scenarios/`, `sweeps/`,
`optimizations/` and `examples/` linked in), and its blocks run there in order, so a later
block can use what an earlier one wrote (docs/FMU.md builds corner.fmu, then FMPy reads it).

- ```sh: every command must exit 0. `cargo run --release --` is the release binary it would run;
  `iwmsim` is that binary on the PATH. A synopsis line (with [OPTIONS] or a PLACEHOLDER) is not a
  command: each of its --flags must be in the subcommand's --help instead.
- ```python: runs with this interpreter (the package and its extras installed).
- ```toml: a sweep or an optimisation problem file, by its keys: written to a file and run
  (a sweep: one case of it, --shard 1/N).
- ```rust: the README's block is a doc test of the `iwmsim` crate (crates/iwmsim/src/lib.rs).
- ```json, ```text and untagged blocks are output, equations or diagrams, not commands.

A `cargo` command runs in the workspace. Skipped, each with its reason (SKIP below): the README's
`cargo test --release --workspace` (the step before this one) and the
benchmark block of docs/PERFORMANCE.md (benchmarks measure the machine and take many minutes;
clippy --all-targets compiles them).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "iwmsim"
LINKED = ["scenarios", "sweeps", "optimizations", "examples"]
NOT_COMMANDS = {"json", "text", ""}
# (document, first line of the block): why it is not run here.
SKIP = {
    ("docs/PERFORMANCE.md", "cargo bench --workspace --bench core -- braking   # the time loop"):
        "benchmarks measure the machine and take many minutes; clippy --all-targets compiles them",
}
PLACEHOLDER = re.compile(r"(^|\s)([A-Z][A-Z_]+(\.[a-z]+)?|[A-Z]+\.\.\.)(\s|$|,)")


def blocks(text: str):
    """(info string, first line number, lines) of each fenced block."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if m:
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            yield m.group(1), i + 1, lines[i + 1 : j]
            i = j
        i += 1


def commands(lines: list[str]):
    """The commands of a shell block: continuations (and indented wrapped lines) joined,
    comments dropped."""
    out, current = [], ""
    for line in lines:
        if line.lstrip().startswith("#"):
            continue
        line = re.sub(r"\s+#\s.*$", "", line)
        if line.rstrip().endswith("\\"):
            current += line.rstrip()[:-1] + " "
            continue
        if not current and line[:1].isspace() and out:  # a wrapped synopsis line
            out[-1] += " " + line.strip()
            continue
        current += line
        if current.strip():
            out.append(current.strip())
        current = ""
    return out


def is_synopsis(command: str) -> bool:
    return "[" in command or bool(PLACEHOLDER.search(command))


def check_synopsis(command: str, where: str) -> None:
    words = shlex.split(command.replace("[", " ").replace("]", " ").replace("|", " "))
    assert words[0] == "iwmsim", f"{where}: a synopsis of something else: {command}"
    sub = [w for w in words[1:3] if re.fullmatch(r"[a-z][a-z-]*", w)]
    helptext = subprocess.run([str(BIN), *sub[:1], "--help"], capture_output=True, text=True, check=True).stdout
    if len(sub) > 1 and f"  {sub[1]} " in helptext:  # a nested subcommand (sweep merge)
        helptext = subprocess.run([str(BIN), *sub[:2], "--help"], capture_output=True, text=True, check=True).stdout
    for flag in re.findall(r"--[a-z][a-z-]*", command):
        assert flag in helptext, f"{where}: `{flag}` of the synopsis is not an option of `iwmsim {' '.join(sub)}`"


def run(argv: list[str] | str, cwd: Path, where: str, env: dict, shell: bool = False) -> None:
    started = time.monotonic()
    done = subprocess.run(argv, cwd=cwd, env=env, shell=shell, capture_output=True, text=True, timeout=900)
    took = time.monotonic() - started
    shown = argv if isinstance(argv, str) else " ".join(argv)
    if done.returncode != 0:
        print(done.stdout[-3000:], done.stderr[-3000:], sep="\n", file=sys.stderr)
        raise SystemExit(f"{where}: `{shown}` failed with exit {done.returncode}")
    print(f"  ok {took:6.1f} s  {shown[:110]}")


def toml_file(lines: list[str], where: str, cwd: Path, env: dict) -> None:
    text = "\n".join(lines) + "\n"
    # Each snippet its own output folder (a doc may hold several problems or sweeps).
    line = where.rsplit(":", 1)[-1]
    if re.search(r"^\[\[objective\]\]", text, re.M):
        (cwd / "problems").mkdir(exist_ok=True)
        path = cwd / "problems" / "snippet.toml"  # `scenario = "../scenarios/..."` resolves
        path.write_text(text)
        run([str(BIN), "optimize", str(path), "-q", "--out", f"snippet-optimization-{line}"], cwd, where, env)
    elif re.search(r"^\[(grid|zip|sample|set)\]", text, re.M):
        path = cwd / "snippet-sweep.toml"
        path.write_text(text)
        run([str(BIN), "sweep", str(path), "-q", "--shard", "1/100000", "--out", f"snippet-sweep-{line}"], cwd, where, env)
    elif re.search(r"^\[(vehicle|quarter_car|suspension|road|tire|brake|motor|manoeuvre|simulation|aero)[.\]]", text, re.M):
        # A scenario, or the part of one a section shows: it must resolve and build.
        path = cwd / "snippet-scenario.toml"
        path.write_text(text)
        run([str(BIN), "check", str(path)], cwd, where, env)
    else:
        raise SystemExit(f"{where}: a toml block that is neither a sweep, an optimisation problem nor a scenario")


def main() -> None:
    assert BIN.is_file(), f"build the release binary first: {BIN}"
    env = dict(os.environ, PATH=f"{BIN.parent}{os.pathsep}{os.environ['PATH']}")
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    ran = 0
    for doc in docs:
        name = doc.relative_to(ROOT).as_posix()
        found = list(blocks(doc.read_text(encoding="utf-8")))
        if not any(info not in NOT_COMMANDS for info, _, _ in found):
            continue
        print(f"== {name}")
        with tempfile.TemporaryDirectory(prefix="iwmsim-snippets-") as tmp:
            cwd = Path(tmp)
            for d in LINKED:
                (cwd / d).symlink_to(ROOT / d)
            for info, line, lines in found:
                where = f"{name}:{line}"
                if info in NOT_COMMANDS:
                    continue
                if (name, lines[0]) in SKIP:
                    print(f"  skipped {where}: {SKIP[(name, lines[0])]}")
                    continue
                if info == "sh":
                    for command in commands(lines):
                        if command == "cargo test --release --workspace":
                            print(f"  skipped {where}: `{command}` is the test step of .ci/run")
                            continue
                        command = command.replace("cargo run --release --", str(BIN))
                        if command.startswith("cargo "):  # a test or a build: in the workspace
                            run(command, ROOT, where, env, shell=True)
                        elif is_synopsis(command):
                            check_synopsis(command, where)
                            print(f"  ok synopsis  {command[:100]}")
                        else:
                            run(command, cwd, where, env, shell=True)
                        ran += 1
                elif info == "python":
                    script = cwd / f"snippet_{line}.py"
                    script.write_text("\n".join(lines) + "\n")
                    run([sys.executable, str(script)], cwd, where, env)
                    ran += 1
                elif info == "toml":
                    toml_file(lines, where, cwd, env)
                    ran += 1
                elif info == "rust":
                    assert name == "README.md", f"{where}: a rust block outside the README is not a doc test"
                else:
                    raise SystemExit(f"{where}: a ```{info} block: say in .ci/snippets.py how it runs")
    print(f"{ran} snippets ran as written")


if __name__ == "__main__":
    main()
