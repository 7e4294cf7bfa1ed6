#!/usr/bin/env python3
"""The pipeline's overhead over `--in-process` (BENCHMARKS.md, "Pipeline (issue 7)").

Runs whole episodes of `vlm-tamp run --no-images --json` in interleaved rounds (one of each
mode per round, in an order rotated from round to round, so a change of load or a position in
the round hits every mode alike) and prints, per mode, the median [min-max] of the episode's
wall time and planning time (from the report), the process's wall time (start-up and shutdown
included) and its CPU time with every child process (user + system, from the kernel's
accounting of waited-for children).

Then, per mode against `in`, the overhead as the median of the rounds' paired ratios (a mode's
episode over the in-process episode of the same round) with a 95 % bootstrap interval of that
median: the VM's speed drifts by up to 1.7x within minutes, which a ratio of two overall
medians does not cancel and a paired ratio mostly does.

    python3 scripts/pipeline-bench.py --rounds 5 [--modes in,w1,w1norec,w2,w4] [--nice -10]

Modes: `in` (--in-process), `wN` (N solver workers, the default local pipeline), `w1norec`
(one worker, recorder off), `w1noviz` (one worker, recorder without the Foxglove channels),
`seqN` (N workers, the manager waiting for each execution's check: `--no-overlap`), `wNhM`
(N workers, hedging delay M ms: `--hedge-ms M`; 0 starts every slot at once). `MODE@PATH` runs
a mode with another build, e.g. `--modes in,w2,w2@/tmp/old-vlm-tamp` (the paired ratios are
always against `in` with `--exe`).
"""

import argparse
import json
import os
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def pipeline_variant(out_dir: Path, name: str, recorder: bool, viz: bool) -> Path:
    """A copy of pipelines/local.toml with the recorder switched as asked."""
    text = (ROOT / "pipelines" / "local.toml").read_text()
    lines = []
    section = None
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            section = stripped
        if section == "[recorder]" and stripped.startswith("enabled"):
            line = f"enabled = {'true' if recorder else 'false'}"
        if section == "[recorder]" and stripped.startswith("viz"):
            line = f"viz = {'true' if viz else 'false'}"
        lines.append(line)
    path = out_dir / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def mode_args(mode: str, tmp: Path) -> list:
    if mode == "in":
        return ["--in-process"]
    if mode == "w1norec":
        return ["--workers", "1", "--pipeline", str(pipeline_variant(tmp, mode, False, False))]
    if mode.startswith("seq") and mode[3:].isdigit():
        return ["--workers", mode[3:], "--no-overlap"]
    if mode == "w1noviz":
        return ["--workers", "1", "--pipeline", str(pipeline_variant(tmp, mode, True, False))]
    if mode.startswith("w") and "h" in mode:
        n, h = mode[1:].split("h", 1)
        if n.isdigit() and h.isdigit():
            return ["--workers", n, "--hedge-ms", h]
    if mode.startswith("w") and mode[1:].isdigit():
        return ["--workers", mode[1:]]
    sys.exit(f"unknown mode {mode!r}: in, wN, seqN, w1norec, w1noviz")


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(exe: str, mode: str, tmp: Path, nice: int, extra: list) -> dict:
    # `MODE@PATH` runs MODE with another build (two commits compared in the same rounds).
    mode, _, other = mode.partition("@")
    exe = other or exe
    out = tmp / f"run-{mode}-{time.monotonic_ns()}"
    cmd = [exe, "run", "--no-images", "--json", "--out", str(out)] + mode_args(mode, tmp) + extra
    if nice:
        cmd = ["nice", "-n", str(nice)] + cmd
    cpu0, t0 = children_cpu(), time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall, cpu = time.monotonic() - t0, children_cpu() - cpu0
    if p.returncode != 0:
        return {"ok": False, "why": f"exit {p.returncode}: {p.stderr.strip().splitlines()[-1:]}"}
    r = json.loads(p.stdout)
    return {
        "ok": bool(r["success"]),
        "why": "" if r["success"] else "episode failed",
        "episode": r["wall_s"],
        "planning": r["planning_s"],
        "process": wall,
        "cpu": cpu,
        "solved": r["solved"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--modes", default="in,w1,w1norec,w2,w4")
    ap.add_argument("--exe", default=str(ROOT / "target" / "release" / "vlm-tamp"))
    ap.add_argument("--nice", type=int, default=0, help="run each episode under nice -n N (root: negative)")
    ap.add_argument("extra", nargs="*", help="more flags for `vlm-tamp run` (after --)")
    a = ap.parse_args()
    modes = a.modes.split(",")
    rows = {m: [] for m in modes}
    with tempfile.TemporaryDirectory(prefix="pipeline-bench-") as tmp:
        tmp = Path(tmp)
        for i in range(a.rounds):
            for m in modes[i % len(modes):] + modes[: i % len(modes)]:
                r = run_once(a.exe, m, tmp, a.nice, a.extra)
                rows[m].append(r)
                state = "ok" if r["ok"] else f"FAILED ({r['why']})"
                detail = f" episode {r['episode']:.2f} s" if r["ok"] else ""
                print(f"round {i + 1} {m:8s} {state}{detail}", file=sys.stderr)
    load = os.getloadavg()
    print(f"load average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print("| mode | ok | episode wall | planning | process wall | CPU (all processes) |")
    print("|---|---|---|---|---|---|")

    def cell(values):
        if not values:
            return "-"
        return f"{statistics.median(values):.2f} [{min(values):.2f}-{max(values):.2f}]"

    base = None
    for m in modes:
        good = [r for r in rows[m] if r["ok"]]
        ep = [r["episode"] for r in good]
        if m == "in" and ep:
            base = statistics.median(ep)
        vs = f" ({100 * (statistics.median(ep) / base - 1):+.0f} %)" if base and ep and m != "in" else ""
        print(
            f"| {m} | {len(good)}/{len(rows[m])} | {cell(ep)}{vs} | {cell([r['planning'] for r in good])} "
            f"| {cell([r['process'] for r in good])} | {cell([r['cpu'] for r in good])} |"
        )

    if base is None:
        return
    print()
    print("| mode | paired rounds | overhead: median of paired ratios | 95 % bootstrap interval |")
    print("|---|---|---|---|")
    rng = random.Random(0)
    for m in modes:
        if m == "in":
            continue
        ratios = [
            r["episode"] / b["episode"] for r, b in zip(rows[m], rows["in"]) if r["ok"] and b["ok"]
        ]
        if not ratios:
            continue
        boot = sorted(
            statistics.median(rng.choices(ratios, k=len(ratios))) for _ in range(2000)
        )
        lo, hi = boot[int(0.025 * len(boot))], boot[int(0.975 * len(boot)) - 1]
        pct = lambda x: f"{100 * (x - 1):+.1f} %"
        print(f"| {m} | {len(ratios)} | {pct(statistics.median(ratios))} | {pct(lo)} .. {pct(hi)} |")


if __name__ == "__main__":
    main()
