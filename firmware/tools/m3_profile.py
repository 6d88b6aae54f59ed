"""Per-function instruction profile of FlightCore::step on the Cortex-M3 under QEMU.

Runs ``build/m3/profile.elf`` with ``-singlestep -d exec,nochain`` (one logged translation
block per executed instruction), cuts the trace at the ``profileMark`` calls of
``targets/m3/profile.cpp`` and prints, per pass, the instructions per iteration spent in
each function itself (self) and in it and everything it calls (inclusive), with the calls
per iteration.  A development tool, slower than ``benchmarks/firmware.py`` and not a
substitute for it: its passes fly 20 other samples right after arming, so their counts
differ from the benchmark's by a few per cent (measured: thesis MARG 16 643 against
16 890, cascade 19 134 against 18 244).

Run: ``python3 firmware/tools/m3_profile.py [--top N]``.
"""

from __future__ import annotations

import argparse
import bisect
import collections
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fwbuild  # noqa: E402

PASSES = {1: "thesis, MARG every tick", 2: "thesis, IMU only", 3: "cascaded, MARG every tick"}
ITERATIONS = 20  # kN in profile.cpp
TRACE = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")


def symbols(elf: Path) -> dict[int, str]:
    out = subprocess.run(["arm-none-eabi-nm", "-C", str(elf)], capture_output=True, text=True, check=True)
    entries = {}
    for line in out.stdout.splitlines():
        parts = line.split(maxsplit=2)
        if len(parts) == 3 and parts[1] in "tTwW":
            entries.setdefault(int(parts[0], 16) & ~1, parts[2])
    return entries


def _runtime(name: str) -> bool:
    """A soft-float / libm routine (not our code)."""
    return name.startswith("__") or name in ("sqrtf", "atan2f", "asinf", "atanf", "sinf", "cosf")


def profile(top: int, callers: bool) -> None:
    fwbuild.make("build/m3/profile.elf")
    elf = fwbuild.BUILD / "m3" / "profile.elf"
    entries = symbols(elf)
    starts = sorted(entries)

    def func_of(pc: int) -> str:
        return entries[starts[bisect.bisect_right(starts, pc) - 1]]

    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "trace.txt"
        subprocess.run(
            [*fwbuild.QEMU_M3, "-singlestep", "-d", "exec,nochain", "-D", str(log), "-kernel", str(elf)],
            check=True, timeout=600,
        )
        mark = next(a for a, n in entries.items() if n == "profileMark")
        current = 0
        marks_seen = 0
        self_c: dict[int, collections.Counter] = {p: collections.Counter() for p in PASSES}
        incl_c: dict[int, collections.Counter] = {p: collections.Counter() for p in PASSES}
        calls: dict[int, collections.Counter] = {p: collections.Counter() for p in PASSES}
        edges: dict[int, collections.Counter] = {p: collections.Counter() for p in PASSES}
        stack: list[str] = []
        with open(log) as fh:
            for line in fh:
                m = TRACE.search(line)
                if not m:
                    continue
                pc = int(m.group(1), 16)
                if pc == mark:
                    marks_seen += 1
                    current = (marks_seen + 1) // 2 if marks_seen % 2 else 0
                    stack = []
                    continue
                if not current:
                    continue
                f = func_of(pc)
                if pc in entries:
                    if stack and not _runtime(stack[-1]):
                        edges[current][(stack[-1], f)] += 1
                    stack.append(f)
                    calls[current][f] += 1
                elif not stack or stack[-1] != f:
                    while stack and stack[-1] != f:
                        stack.pop()
                    if not stack:
                        stack.append(f)
                self_c[current][f] += 1
                for g in set(stack):
                    incl_c[current][g] += 1
    for p, name in PASSES.items():
        total = sum(self_c[p].values()) / ITERATIONS
        print(f"\npass {p}: {name}: {total:.0f} instructions per iteration (the driver loop included)")
        print(f"  {'function':58s} {'self':>8s} {'incl':>8s} {'calls':>6s}")
        for f, _ in incl_c[p].most_common(top):
            print(f"  {f[:58]:58s} {self_c[p][f] / ITERATIONS:8.0f} {incl_c[p][f] / ITERATIONS:8.0f}"
                  f" {calls[p][f] / ITERATIONS:6.1f}")
        if callers:
            print("  runtime calls per iteration, by caller:")
            per: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
            for (a, b), c in edges[p].items():
                if _runtime(b):
                    per[a][b] += c
            for a, cnt in sorted(per.items(), key=lambda kv: -sum(kv[1].values())):
                desc = ", ".join(f"{b} {c / ITERATIONS:g}" for b, c in cnt.most_common())
                print(f"    {a[:50]:50s} {desc}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=30, help="functions listed per pass")
    ap.add_argument("--callers", action="store_true", help="soft-float/libm calls by caller")
    args = ap.parse_args(argv)
    profile(args.top, args.callers)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
