"""Inclusive instruction counts per function from an uncompressed callgrind file.

callgrind writes a call as `cfn=<callee>`, then `calls=N <pos>`, then `<pos> <Ir>`: the inclusive cost
of those N calls. Summing those lines over the file gives, per callee, how often it was called and
the instructions spent inside it (callees included). Files must be written with
--compress-strings=no --compress-pos=no (names in full on every line). Used by
toolchain/resource-figures.sh and tests/timing/cost_model.sh.
"""
import re

ON_STEP = re.compile(r"(?:slipnav::)?([\w:]+)::on_step\(slipnav::CycleContext const&\)")


def inclusive_costs(path):
    """(calls, instructions): two dicts keyed by the callee's full name."""
    calls, cost, cfn, pending = {}, {}, None, None
    with open(path, errors="replace") as f:
        for line in f:
            if line.startswith("cfn="):
                cfn = line[4:].strip()
            elif line.startswith("calls="):
                pending = (cfn, int(line.split()[0][6:]))
            elif pending is not None:
                parts = line.split()
                if len(parts) >= 2:
                    fn, n = pending
                    calls[fn] = calls.get(fn, 0) + n
                    cost[fn] = cost.get(fn, 0) + int(parts[1])
                pending = None
    return calls, cost


def on_step_costs(calls, cost):
    """{class name: (runs, instructions)} of every X::on_step(CycleContext const&) called at least
    once (GCC's [clone .part.N] pieces do not match: they are inside their on_step's inclusive cost)."""
    rows = {}
    for fn, n in calls.items():
        m = ON_STEP.fullmatch(fn)
        if m and n > 0:
            runs, ir = rows.get(m.group(1), (0, 0))
            rows[m.group(1)] = (runs + n, ir + cost[fn])
    return rows
