#!/usr/bin/env python3
"""Compare `vlm-tamp pddl solve` with Fast Downward (lama-first) and SymK (top-k).

Fast Downward and SymK are GPL programs: they are installed from PyPI into a throw-away
virtual environment (default /tmp/pddl-compare-venv) and only ever run as separate processes.
Nothing of theirs is vendored or linked.

Benchmarks are not bundled: pass a directory holding one sub-directory per IPC domain
(domain.pddl + problem files, as in Fast Downward's benchmark collection), e.g.

    scripts/pddl-compare/compare.py --bench-dir /tmp/ipc --per-domain 5

Prints a markdown table: instances solved, median wall and CPU time (whole process: FD's times
include its Python translator), the misses of "ours <= 2x FD's CPU time" and median plan length,
then top-k CPU times against SymK. Every limit is CPU time (see README.md).
"""

import argparse
import json
import os
import re
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_DOMAINS = [
    "blocks", "gripper", "logistics00", "depot", "driverlog", "miconic", "satellite",
    "zenotravel", "rovers", "psr-small", "elevators-sat08-strips", "transport-sat08-strips",
    "miconic-fulladl", "tpp", "visitall-sat11-strips", "sokoban-sat08-strips",
]

ROOT = Path(__file__).resolve().parents[2]


def natural_key(s):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


def ensure_venv(venv):
    py = Path(venv) / "bin" / "python"
    if not py.exists():
        print(f"creating {venv} with up-fast-downward and up-symk (GPL, run as processes only)", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "up-fast-downward", "up-symk"], check=True)
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    fd = Path(site) / "up_fast_downward" / "downward" / "fast-downward.py"
    symk = Path(site) / "up_symk" / "symk" / "fast-downward.py"
    for p in (fd, symk):
        if not p.exists():
            sys.exit(f"missing {p}; remove {venv} and run again")
    return py, fd, symk


def domain_for(problem: Path):
    d = problem.parent
    stem = problem.stem
    for cand in (d / f"domain_{problem.name}", d / f"{stem.split('-')[0]}-domain.pddl", d / "domain.pddl"):
        if cand.exists():
            return cand
    return None


def instances(bench, domains, per_domain, offset=0, only=None):
    out = []
    for dom in domains:
        d = Path(bench) / dom
        if not d.is_dir():
            print(f"skipping {dom}: no {d}", file=sys.stderr)
            continue
        probs = sorted((p for p in d.glob("*.pddl") if "domain" not in p.name), key=lambda p: natural_key(p.name))
        for p in probs[offset:offset + per_domain]:
            if only and f"{dom}/{p.name}" not in only:
                continue
            dp = domain_for(p)
            if dp:
                out.append((dom, dp, p))
    return out


def children_cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def group_cpu(pgid):
    """CPU seconds of every live process of group `pgid`, with the children each reaped: a
    time-out kills the group, and processes killed that way are never counted in
    RUSAGE_CHILDREN (their parent dies with them)."""
    total = 0
    tick = os.sysconf("SC_CLK_TCK")
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid:
            total += sum(int(f) for f in fields[11:15]) / tick
    return total


def cpu_limited(seconds):
    """preexec_fn: limit the child (and what it starts) to `seconds` of CPU time."""
    def set_limit():
        resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + 1))
    return set_limit


def run(cmd, timeout, cwd, cpu=None, cpu_limit=None):
    """Run cmd; wall seconds are returned, CPU seconds (user + sys of the process and every
    descendant it waited for) are stored in cpu["cpu"] when a dict is passed."""
    start, c0 = time.monotonic(), children_cpu()
    pre = cpu_limited(cpu_limit) if cpu_limit else None
    # A session of its own, so that a time-out stops FD's translator and search too.
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=pre, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
        res = proc.returncode, out, err, time.monotonic() - start
    except subprocess.TimeoutExpired:
        killed = group_cpu(proc.pid)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        res = None, "", "", time.monotonic() - start
    else:
        killed = 0
    if cpu is not None:
        cpu["cpu"] = max(children_cpu() - c0, killed)
    return res


WALL_FACTOR = 10


def wall_timeout(limit):
    """Wall-clock backstop for a run limited to `limit` CPU seconds."""
    return WALL_FACTOR * limit + 30


def plan_length(path: Path):
    return sum(1 for line in path.read_text().splitlines() if line.strip() and not line.startswith(";"))


def plan_cost(path: Path):
    m = re.search(r"; cost = (\d+)", path.read_text())
    return int(m.group(1)) if m else None


def run_fd(py, fd, dom, prob, limit, work):
    plan = work / "fd_plan"
    for f in work.glob("fd_plan*"):
        f.unlink()
    c = {}
    code, _, _, wall = run([str(py), str(fd), "--overall-time-limit", f"{limit}s", "--plan-file", str(plan),
                            "--alias", "lama-first", str(dom), str(prob)], wall_timeout(limit), work, c)
    if plan.exists():
        return {"solved": True, "time": wall, "cpu": c["cpu"], "length": plan_length(plan)}
    return {"solved": False, "time": wall, "cpu": c["cpu"], "code": code}


def run_symk(py, symk, dom, prob, k, limit, work):
    for f in work.glob("sk_plan*"):
        f.unlink()
    search = f"symk_bd(plan_selection=top_k(num_plans={k},dump_plans=false))"
    c = {}
    code, _, _, wall = run([str(py), str(symk), "--overall-time-limit", f"{limit}s", "--plan-file",
                            str(work / "sk_plan"), str(dom), str(prob), "--search", search], wall_timeout(limit),
                           work, c)
    plans = sorted(work.glob("sk_plan*"), key=lambda p: natural_key(p.name))
    costs = [plan_cost(p) for p in plans]
    # Exit code 0 with fewer than k plans means SymK proved there are no more.
    done = code == 0 and len(plans) > 0
    return {"solved": done, "time": wall, "cpu": c["cpu"], "plans": len(plans), "costs": costs}


def run_ours(ours, dom, prob, limit, work, k=None):
    # As Fast Downward's limits, ours is CPU time (a loaded machine stretches wall time);
    # the wall limit is only a backstop.
    cmd = [str(ours), "pddl", "solve", str(dom), str(prob), "--time-limit", str(wall_timeout(limit)), "--json"]
    if k:
        cmd += ["--top-k", str(k)]
    c = {}
    code, out, err, wall = run(cmd, wall_timeout(limit) + 30, work, c, cpu_limit=limit)
    try:
        j = json.loads(out)
    except (json.JSONDecodeError, TypeError):
        return {"solved": False, "time": wall, "cpu": c["cpu"], "code": code, "error": err.strip()[:200]}
    plans = j.get("plans", [])
    res = {"solved": code == 0 and bool(plans), "time": wall, "cpu": c["cpu"], "plans": len(plans),
           "costs": [p["cost"] for p in plans], "status": j.get("status")}
    if plans:
        res["length"] = len(plans[0]["actions"])
        pf = work / "our_plan"
        pf.write_text("\n".join(plans[0]["actions"]) + "\n")
        vcode, vout, _, _ = run([str(ours), "pddl", "validate", str(dom), str(prob), str(pf)], 120, work)
        res["valid"] = vcode == 0
        if vcode != 0:
            res["validate"] = vout.strip()[:200]
    if k and res["solved"] and j.get("status") == "solved" and len(plans) < k:
        res["exhausted"] = True
    return res


def med(xs):
    return f"{statistics.median(xs):.2f}" if xs else "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", help="directory with one folder per IPC domain")
    ap.add_argument("--domains", nargs="*", default=DEFAULT_DOMAINS)
    ap.add_argument("--per-domain", type=int, default=5, help="N problems of each domain (natural order)")
    ap.add_argument("--offset", type=int, default=0, help="skip the first M problems of each domain")
    ap.add_argument("--time-limit", type=int, default=60)
    ap.add_argument("--top-k", type=int, default=12)
    ap.add_argument("--venv", default="/tmp/pddl-compare-venv")
    ap.add_argument("--ours", default=str(ROOT / "target" / "release" / "vlm-tamp"))
    ap.add_argument("--skip-topk", action="store_true")
    ap.add_argument("--topk-only", action="store_true", help="run only SymK and our top-k (no FD, "
                    "no satisficing run of ours)")
    ap.add_argument("--reuse-symk", help="take SymK's results from this earlier --json-out file where it "
                    "has the instance (to time a new build of ours against the same SymK runs)")
    ap.add_argument("--reuse-fd", nargs="*", help="take FD's results from these earlier --json-out files "
                    "where they have the instance (to time a new build of ours against the same FD runs)")
    ap.add_argument("--json-out", help="write per-instance results here")
    ap.add_argument("--only", nargs="*", help="run only these DOMAIN/PROBLEM.pddl (within the selection)")
    ap.add_argument("--from-json", nargs="*", help="print the report of earlier --json-out files instead "
                    "of running (later files replace earlier rows of the same instance)")
    a = ap.parse_args()
    if a.from_json:
        merged = {}
        for f in a.from_json:
            for r in json.loads(Path(f).read_text()):
                merged[(r["domain"], r["problem"])] = r
        print(report(list(merged.values()), a))
        return

    if not a.bench_dir:
        sys.exit("--bench-dir is required (or --from-json)")
    ours = Path(a.ours)
    if not ours.exists():
        sys.exit(f"{ours} not found: build it with `cargo build --release -p vlm-tamp`")
    py, fd, symk = ensure_venv(a.venv)
    insts = instances(a.bench_dir, a.domains, a.per_domain, a.offset, a.only)
    if not insts:
        sys.exit("no instances found")
    work = Path(tempfile.mkdtemp(prefix="pddl-compare-"))
    earlier_symk = {}
    if a.reuse_symk:
        earlier_symk = {(r["domain"], r["problem"]): r["symk"] for r in json.loads(Path(a.reuse_symk).read_text())
                        if "symk" in r}
    earlier_fd = {}
    for f in a.reuse_fd or []:
        earlier_fd.update({(r["domain"], r["problem"]): r["fd"] for r in json.loads(Path(f).read_text())
                           if "fd" in r})
    rows = []
    for i, (dom, dp, pp) in enumerate(insts, 1):
        r = {"domain": dom, "problem": pp.name, "load": os.getloadavg()[0]}
        if not a.topk_only:
            r["fd"] = earlier_fd.get((dom, pp.name)) or run_fd(py, fd, dp, pp, a.time_limit, work)
            r["ours"] = run_ours(ours, dp, pp, a.time_limit, work)
        if a.topk_only or not a.skip_topk:
            r["symk"] = earlier_symk.get((dom, pp.name)) or run_symk(py, symk, dp, pp, a.top_k, a.time_limit, work)
            r["ours_topk"] = run_ours(ours, dp, pp, a.time_limit, work, k=a.top_k)
        rows.append(r)
        line = f"[{i}/{len(insts)}] {dom}/{pp.name} (load {r['load']:.1f}):"
        if "fd" in r:
            f, o = r["fd"], r["ours"]
            line += (f" fd {'ok' if f['solved'] else '--'} {f['time']:.2f}s ({f['cpu']:.2f} cpu)"
                     f" | ours {'ok' if o['solved'] else '--'} {o['time']:.2f}s ({o['cpu']:.2f} cpu)")
        if "symk" in r:
            line += (f" | symk {r['symk']['plans']}p {r['symk']['time']:.2f}s ({r['symk']['cpu']:.2f} cpu)"
                     f" | ours-k {r['ours_topk'].get('plans', 0)}p {r['ours_topk']['time']:.2f}s"
                     f" ({r['ours_topk']['cpu']:.2f} cpu)")
        print(line, file=sys.stderr, flush=True)
        if a.json_out:
            Path(a.json_out).write_text(json.dumps(rows, indent=1))
    shutil.rmtree(work, ignore_errors=True)
    if a.json_out:
        Path(a.json_out).write_text(json.dumps(rows, indent=1))
    print(report(rows, a))


def report(rows, a):
    which = f"problems {a.offset + 1}-{a.offset + a.per_domain}" if a.offset else f"first {a.per_domain}"
    loads = [r["load"] for r in rows if "load" in r]
    load = f"load average {min(loads):.1f}-{max(loads):.1f}" if loads else "load not recorded"
    out = [f"Instances: {which} of each domain, {a.time_limit} s CPU limit, one process at a time, {load}."]
    if rows and "fd" in rows[0]:
        out += satisficing_report(rows)
    if rows and "symk" in rows[0]:
        out += topk_report(rows, a)
    return "\n".join(out)


def satisficing_report(rows):
    out = ["", "Satisficing: "
           "wall and CPU (user + sys of the process and its children) seconds of the whole process "
           "(FD: driver + Python translator + search). Medians over instances both solve; "
           "\"> 2x FD\" counts those FD solves that ours does not solve or solves in more than twice FD's CPU time.",
           ""]
    out.append("| domain | n | FD solved | ours solved | FD median wall | ours median wall | FD median CPU "
               "| ours median CPU | ours > 2x FD (CPU) | FD median len | ours median len | invalid |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    doms = list(dict.fromkeys(r["domain"] for r in rows))
    misses = []
    for dom in doms + ["**all**"]:
        rs = rows if dom == "**all**" else [r for r in rows if r["domain"] == dom]
        both = [r for r in rs if r["fd"]["solved"] and r["ours"]["solved"]]
        miss = [r for r in rs if r["fd"]["solved"]
                and (not r["ours"]["solved"] or r["ours"]["cpu"] > 2 * r["fd"]["cpu"])]
        if dom != "**all**":
            misses += miss
        bad = sum(1 for r in rs if r["ours"].get("valid") is False)
        out.append(f"| {dom} | {len(rs)} | {sum(r['fd']['solved'] for r in rs)} | {sum(r['ours']['solved'] for r in rs)} "
                   f"| {med([r['fd']['time'] for r in both])} | {med([r['ours']['time'] for r in both])} "
                   f"| {med([r['fd']['cpu'] for r in both])} | {med([r['ours']['cpu'] for r in both])} | {len(miss)} "
                   f"| {med([r['fd']['length'] for r in both])} | {med([r['ours']['length'] for r in both])} | {bad} |")
    if misses:
        out += ["", "Misses of \"ours <= 2x FD\" (CPU seconds):", ""]
        for r in misses:
            o = f"{r['ours']['cpu']:.2f}" if r["ours"]["solved"] else "unsolved"
            out.append(f"- {r['domain']}/{r['problem']}: FD {r['fd']['cpu']:.2f}, ours {o}")
    unsolved = [r for r in rows if not r["fd"]["solved"] and not r["ours"]["solved"]]
    if unsolved:
        out += ["", "Neither solves: " + ", ".join(f"{r['domain']}/{r['problem']}" for r in unsolved)]
    return out


def topk_report(rows, a):
    out = ["", f"Top-{a.top_k}: SymK `symk_bd` top-k vs `vlm-tamp pddl solve --top-k {a.top_k}` "
                "(solved = all k plans, or fewer with the space proven exhausted); \"slower\" by CPU time.", ""]
    doms = list(dict.fromkeys(r["domain"] for r in rows))
    out.append("| domain | n | SymK solved | ours solved | SymK median CPU | ours median CPU | ours slower "
               "| cost sequences equal |")
    out.append("|---|---|---|---|---|---|---|---|")
    for dom in doms + ["**all**"]:
        rs = rows if dom == "**all**" else [r for r in rows if r["domain"] == dom]
        both = [r for r in rs if r["symk"]["solved"] and r["ours_topk"]["solved"]]
        slower = sum(1 for r in both if r["ours_topk"]["cpu"] > r["symk"]["cpu"])
        slower += sum(1 for r in rs if r["symk"]["solved"] and not r["ours_topk"]["solved"])
        eq = sum(1 for r in both if r["symk"]["costs"] == r["ours_topk"]["costs"])
        out.append(f"| {dom} | {len(rs)} | {sum(r['symk']['solved'] for r in rs)} | {sum(r['ours_topk']['solved'] for r in rs)} "
                   f"| {med([r['symk']['cpu'] for r in both])} | {med([r['ours_topk']['cpu'] for r in both])} "
                   f"| {slower} | {eq}/{len(both)} |")
    slow = [r for r in rows if r["symk"]["solved"]
            and (not r["ours_topk"]["solved"] or r["ours_topk"]["cpu"] > r["symk"]["cpu"])]
    if slow:
        out += ["", "Slower than SymK (CPU seconds):", ""]
        for r in slow:
            o = r["ours_topk"]
            ours = f"{o['cpu']:.2f} ({o['cpu'] / max(r['symk']['cpu'], 1e-9):.2f}x)" if o["solved"] else "unsolved"
            out.append(f"- {r['domain']}/{r['problem']}: SymK {r['symk']['cpu']:.2f}, ours {ours}")
    return out


if __name__ == "__main__":
    main()
