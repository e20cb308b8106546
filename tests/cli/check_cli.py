#!/usr/bin/env python3
"""The command line of a slipnav program, checked for every subcommand the program lists.

  check_cli.py PROGRAM OUT_DIR

The subcommands come from `PROGRAM --list-commands` (and must match the ones `PROGRAM --help`
shows), so a new subcommand cannot escape. For each: `--help` exits 0 and gives every option a
default (or REQUIRED); an unknown option, a value-taking option without its value, a number option
given a word and a ranged option given a value beyond its range each exit 2 naming the option with
the subcommand's usage, and leave the --out directory unwritten. Then --version against the
"version" summary.json records, no command / unknown command, and the bash completion.
"""
import json
import os
import re
import shutil
import subprocess
import sys

prog, out = sys.argv[1], sys.argv[2]
name = os.path.basename(prog)
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg)


def run(*args):
    # A refusal takes milliseconds; a command that instead starts its job is cut off (and fails).
    try:
        p = subprocess.run([prog, *args], capture_output=True, text=True, timeout=10)
    except subprocess.TimeoutExpired:
        return -1, "", f"<still running after 10 s: {' '.join(args)}>"
    return p.returncode, p.stdout, p.stderr


def options(help_text):
    """(names, type label, description) of each option entry in a --help text."""
    entries, cur = [], None
    section = None
    for line in help_text.splitlines():
        if re.match(r"^\S.*:$", line):
            section = line
            continue
        m = re.match(r"^  (-\S+)(.*)$", line)
        if section == "Options:" and m:
            cur = [m.group(1), m.group(2)]
            entries.append(cur)
        elif cur is not None and line.startswith("    "):
            cur[1] += " " + line.strip()
    return entries


def refused(cmd, args, needle, what):
    target = os.path.join(out, cmd.replace(" ", "_") + "-" + what)
    shutil.rmtree(target, ignore_errors=True)
    argv = cmd.split() + args + (["--out", target] if "--out" not in args else [])
    rc, so, se = run(*argv)
    if rc != 2:
        fail(f"{name} {' '.join(argv)}: exit {rc}, expected 2 ({what})")
    if needle not in se:
        fail(f"{name} {' '.join(argv)}: stderr does not name {needle} ({what}): {se[-300:]!r}")
    if f"Usage: {name} {cmd}".rstrip() not in se:
        fail(f"{name} {' '.join(argv)}: stderr does not show the usage of '{cmd}' ({what})")
    if os.path.exists(target):
        fail(f"{name} {' '.join(argv)}: wrote {target} although refused ({what})")


os.makedirs(out, exist_ok=True)
rc, listed, _ = run("--list-commands")
commands = listed.split()  # none: a program without subcommands (slipnav-flight), checked as one
rc2, top_help, _ = run("--help")
if rc != 0 or rc2 != 0:
    fail(f"{name} --list-commands / --help: exit {rc} / {rc2}")
shown = re.findall(r"^  (\S+)  ", top_help.split("Subcommands:")[-1], re.M) if "Subcommands:" in top_help else []
if sorted(shown) != sorted(commands):
    fail(f"{name} --help shows {shown}, --list-commands {commands}")
if name == "slipnav" and not commands:
    fail("slipnav lists no subcommands")

checks = 0
kinds = {}
for cmd in commands or [""]:
    rc, h, se = run(*cmd.split(), "--help")
    if rc != 0 or f"Usage: {name} {cmd}".rstrip() not in h:
        fail(f"{name} {cmd} --help: exit {rc}, usage line missing")
    opts = options(h)
    for names, rest in opts:
        if "--help" in names or "--version" in names:
            continue
        if "(default: " not in rest and "REQUIRED" not in rest:
            fail(f"{name} {cmd} --help: {names} shows no default")
    refused(cmd, [f"--frobnicate-{cmd or 'x'}"], f"--frobnicate-{cmd or 'x'}", "unknown option")
    checks += 1
    # One bad value per command (each process start costs ~0.15 s of CPU), the kind rotating
    # over the commands so every kind is exercised on several of them.
    value_opts = [(n.split(",")[-1], r) for n, r in opts if re.match(r"^ (TEXT|INT|UINT|FLOAT|\{)", r)]
    bad = []
    if value_opts:
        opt = value_opts[-1][0]  # the last: no other option's value can follow it
        bad.append(([opt], opt, "missing value"))
    for opt, r in value_opts:
        if re.match(r"^ (INT|UINT|FLOAT)", r):
            bad.append(([opt, "not-a-number"], opt, "wrong type"))
            break
    for opt, r in value_opts:
        m = re.match(r"^ (INT|FLOAT) in \[(\S+) - (\S+)\]", r)
        if m:
            beyond = float(m.group(3)) * 10 + 1 if m.group(1) == "FLOAT" else int(m.group(3)) * 10 + 1
            bad.append(([opt, str(beyond)], opt, "out of range"))
            break
    for opt, r in value_opts:
        if re.match(r"^ \{([^}]*)\}", r):
            bad.append(([opt, "no-such-choice"], opt, "not a choice"))
            break
    if bad:
        args, needle, what = min(bad, key=lambda b: kinds.get(b[2], 0))  # the kind checked least so far
        refused(cmd, args, needle, what)
        kinds[what] = kinds.get(what, 0) + 1

# --version: the string summary.json records.
rc, v, _ = run("--version")
if rc != 0 or not re.match(rf"^{re.escape(name)} \d+\.\d+\.\d+\+(g[0-9a-f]{{12}}(\.dirty)?|unknown)$", v.strip()):
    fail(f"{name} --version: exit {rc}, {v!r}")
if "replay-reference" in commands:
    ref = os.path.join(out, "reference")
    rc, _, se = run("replay-reference", "--out", ref, "--duration-s", "0.05")
    try:
        recorded = json.load(open(os.path.join(ref, "summary.json")))["version"]
    except (OSError, KeyError, ValueError) as e:
        recorded = f"<{e}>"
    if rc != 0 or v.strip() != f"{name} {recorded}":
        fail(f"--version says {v.strip()!r}, summary.json records {recorded!r} (exit {rc})")

# No command, an unknown command.
if commands:
    rc, _, se = run()
    if rc != 2 or "Usage:" not in se:
        fail(f"{name} with no command: exit {rc}")
    rc, _, se = run("no-such-command")
    if rc != 2 or "no-such-command" not in se:
        fail(f"{name} no-such-command: exit {rc}, {se[-200:]!r}")

# Bash completion: valid bash, completes the commands, a subcommand's options and a choice.
rc, script, _ = run("--completion", "bash")
comp = os.path.join(out, "completion.bash")
open(comp, "w").write(script)


def complete(*words):
    line = " ".join(words)
    sh = (f"source '{comp}'; COMP_WORDS=({line}); COMP_CWORD={len(words) - 1}; "
          f"_{name.replace('-', '_')}_complete; printf '%s\\n' \"${{COMPREPLY[@]}}\"")
    p = subprocess.run(["bash", "-c", sh], capture_output=True, text=True, timeout=30)
    return p.stdout.split()


if rc != 0 or subprocess.run(["bash", "-n", comp]).returncode != 0:
    fail(f"{name} --completion bash: exit {rc} or not valid bash")
elif commands:
    got = complete(name, "''")
    if sorted(c for c in got if not c.startswith("-")) != sorted(commands):
        fail(f"completion of '{name} ' gives {got}")
    if "--scenario" not in complete(name, "simulate", "--sc"):
        fail("completion of 'simulate --sc' lacks --scenario")
    if "mars-yard" not in complete(name, "simulate", "--scenario", "''"):
        fail("completion of 'simulate --scenario ' lacks mars-yard")

for what in ("missing value", "wrong type", "out of range", "not a choice"):
    if len(commands) >= 4 and kinds.get(what, 0) == 0:
        fail(f"no subcommand was checked for '{what}'")
print(f"{name}: {len(commands)} subcommands; unknown option refused by each; bad values {kinds}; "
      f"{len(failures)} failures")
sys.exit(1 if failures else 0)
