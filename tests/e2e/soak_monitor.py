#!/usr/bin/env python3
"""The soak test's measurements (Python's standard library only).

  soak_monitor.py watch CSV PID SIM OUT  every 0.2 s, one line "time steps rss_kB fds cpu_s" into OUT:
                                        the simulation's steps (rows of its --diag CSV, written every
                                        step), the server's (PID) resident memory and open files, and
                                        the CPU time of the ranks (the children of mpirun, SIM), until
                                        the file OUT.stop appears or PID ends
  soak_monitor.py check OUT PHASES      compares the step rate while clients were connected with the
                                        rate while none were, checks the server's memory; exits 2
                                        when only the rate is off, 1 on any other violation.
                                        PHASES: lines "time quiet|loaded|attacked|end [REPORT]",
                                        REPORT the phase's crowd.py report.

Step rate: the least-squares slope of steps over wall time within each phase (from 0.5 s after it
began; a slope over all samples, not a difference of two, so that whole steps do not quantise it),
and the same over the ranks' CPU time. Each loaded phase's rate is divided by the mean of the two
quiet phases around it, which takes out a steady drift of the machine's speed; the rate is off when
the median of these ratios is under 1 - IRIS_SOAK_RATE_TOLERANCE (0.10) for both. With phases
"attacked" (the same honest clients, same seeds, and attacker.py beside them), the median ratio of
those phases over that of the loaded ones must not be under 1 - tolerance either, for both rates, nor
the frames each steady viewer got per step made (its frames per second over the phase's step rate)
in the attacked phases over those in the loaded ones. Other work on the
machine takes CPU time from the simulation and moves only the first; what the clients could do to it
(work added on its side, a stalled rank 0 that the others wait for, polling) moves both.
"""
import json
import os
import statistics
import sys
import time

TOLERANCE = float(os.environ.get("IRIS_SOAK_RATE_TOLERANCE", "0.10"))
RSS_HEADROOM_KB = 64 * 1024   # over the server's memory before any client came
RSS_GROWTH_KB = 8 * 1024      # from the first loaded phases to the last ones


def proc_status(pid):
    rss = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    return rss, len(os.listdir(f"/proc/{pid}/fd"))


def cpu_seconds(parent):
    """User + system time of the children of `parent` (the ranks under mpirun), all their threads."""
    total = 0
    try:
        with open(f"/proc/{parent}/task/{parent}/children") as f:
            children = f.read().split()
    except OSError:
        return 0.0
    for c in children:
        try:
            with open(f"/proc/{c}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])  # utime, stime (fields 14 and 15)
        except (OSError, IndexError, ValueError):
            pass
    return total / os.sysconf("SC_CLK_TCK")


def watch(csv, pid, sim, out):
    newlines, offset = 0, 0
    with open(out, "w", buffering=1) as log:
        while not os.path.exists(out + ".stop"):
            try:
                with open(csv, "rb") as f:
                    f.seek(offset)
                    chunk = f.read()
                    offset += len(chunk)
                    newlines += chunk.count(b"\n")
            except FileNotFoundError:
                pass
            try:
                rss, fds = proc_status(pid)
            except (FileNotFoundError, ProcessLookupError):
                break
            # The header and the row of step 0 are not steps taken.
            log.write(f"{time.time():.3f} {max(0, newlines - 2)} {rss} {fds} {cpu_seconds(sim):.2f}\n")
            time.sleep(0.2)


def rate(samples, begin, end, margin=0.5, cpu=False):
    """Steps per second (of wall time, or of the ranks' CPU time) over [begin + margin, end]: the
    slope of a least-squares line, or None."""
    inside = [(c if cpu else t, s) for t, s, _, _, c in samples if begin + margin <= t <= end]
    if len(inside) < 5:
        return None
    mt = sum(t for t, _ in inside) / len(inside)
    ms = sum(s for _, s in inside) / len(inside)
    var = sum((t - mt) ** 2 for t, _ in inside)
    return sum((t - mt) * (s - ms) for t, s in inside) / var if var > 0 else None


def compare(samples, phases, cpu, which="loaded"):
    """(ratios of each `which` phase's rate to the mean of the quiet phases around it, quiet rates, its rates)."""
    rates = [rate(samples, t0, t1, cpu=cpu) for (t0, _, _), (t1, _, _) in zip(phases, phases[1:])]
    kinds = [kind for _, kind, _ in phases[:-1]]
    ratios, quiet, loaded = [], [], []
    for k, kind in enumerate(kinds):
        if rates[k] is None:
            continue
        if kind == "quiet":
            quiet.append(rates[k])
        elif kind == which:
            loaded.append(rates[k])
            around = [rates[j] for j in (k - 1, k + 1) if 0 <= j < len(kinds) and kinds[j] == "quiet" and rates[j]]
            if len(around) == 2:
                ratios.append(rates[k] / (sum(around) / 2))
    return ratios, quiet, loaded


RATE_VIOLATIONS = ("the clients slowed", "the attacker slowed")


def attacked(samples, phases, wall, cpu, violations):
    """The phases with the attacker beside the honest clients against those with the honest clients
    alone: the step rate (each phase over the quiet ones around it, medians compared, per wall and
    per CPU second) and the steady viewers' frames per second (crowd.py's steady_fps). Returns
    whether a rate is off."""
    off = False
    ratios = {}
    for name, honest, which in (("of wall time", wall, False), ("of the ranks' CPU time", cpu, True)):
        under = compare(samples, phases, cpu=which, which="attacked")
        if len(under[0]) < 2 or len(honest[0]) < 2:
            violations.append(f"too few phases to compare the step rate {name} under attack")
            return off
        ratios[name] = statistics.median(under[0]) / statistics.median(honest[0])
        print(f"soak: attacker: steps per second {name} with the attacker {' '.join(f'{r:.2f}' for r in under[2])} "
              f"(over the quiet phases around: {' '.join(f'{r:.3f}' for r in under[0])}); with the honest clients alone "
              f"{' '.join(f'{r:.2f}' for r in honest[2])} ({' '.join(f'{r:.3f}' for r in honest[0])}); "
              f"attacked over honest {ratios[name]:.3f}")
    if all(r < 1 - TOLERANCE for r in ratios.values()):
        off = True
        w, c = ratios["of wall time"], ratios["of the ranks' CPU time"]
        violations.append(f"the attacker slowed the simulation by {100 * (1 - w):.1f} % (per CPU second: "
                          f"{100 * (1 - c):.1f} %; limit {100 * TOLERANCE:.0f} %)")
    # Frames each steady viewer got per step the simulation made in that phase: a viewer cannot get
    # more frames than there are steps, and a slower step rate (checked above, per wall and per CPU
    # second, so that other work on the machine is told apart from the attacker) gives fewer; what
    # the attacker must not do is make the server deliver fewer of the frames there are.
    per_step = {"loaded": [], "attacked": []}
    fps = {"loaded": [], "attacked": []}
    for (t0, kind, report), (t1, _, _) in zip(phases, phases[1:]):
        if kind not in per_step or not report:
            continue
        try:
            with open(report) as f:
                value = json.load(f)["steady_fps"]
        except (OSError, ValueError, KeyError):
            violations.append(f"no frame rate in {report}")
            continue
        steps = rate(samples, t0, t1)
        fps[kind].append(value)
        if steps:
            per_step[kind].append(value / steps)
    if len(per_step["loaded"]) < 2 or len(per_step["attacked"]) < 2:
        violations.append("too few phases to compare the viewers' frame rate under attack")
        return off
    raw = statistics.median(fps["attacked"]) / statistics.median(fps["loaded"])
    ratio = statistics.median(per_step["attacked"]) / statistics.median(per_step["loaded"])
    print(f"soak: attacker: frames per second to each steady viewer with the attacker {' '.join(f'{r:.1f}' for r in fps['attacked'])}, "
          f"with the honest clients alone {' '.join(f'{r:.1f}' for r in fps['loaded'])} (attacked over honest {raw:.3f}); "
          f"frames per step made: {' '.join(f'{r:.3f}' for r in per_step['attacked'])} with the attacker, "
          f"{' '.join(f'{r:.3f}' for r in per_step['loaded'])} without; attacked over honest {ratio:.3f}")
    if ratio < 1 - TOLERANCE:
        off = True
        violations.append(f"the attacker slowed the honest viewers' frames by {100 * (1 - ratio):.1f} % of the frames made "
                          f"(limit {100 * TOLERANCE:.0f} %)")
    return off


def check(out, phases_file):
    samples = []
    with open(out) as f:
        for line in f:
            p = line.split()
            if len(p) == 5:
                samples.append((float(p[0]), int(p[1]), int(p[2]), int(p[3]), float(p[4])))
    phases = []
    with open(phases_file) as f:
        for line in f:
            p = line.split()
            phases.append((float(p[0]), p[1], p[2] if len(p) > 2 else None))
    violations = []
    wall = compare(samples, phases, cpu=False)
    cpu = compare(samples, phases, cpu=True)
    rss_by_loaded_phase, rss_before = [], None
    for (t0, kind, _), (t1, _, _) in zip(phases, phases[1:]):
        rss = [r for t, _, r, _, _ in samples if t0 <= t <= t1]
        if kind == "quiet" and rss_before is None and rss:
            rss_before = statistics.median(rss)
        if kind in ("loaded", "attacked") and rss:
            rss_by_loaded_phase.append(max(rss))
    rate_off = False
    for name, (ratios, quiet, loaded) in (("of wall time", wall), ("of the ranks' CPU time", cpu)):
        if len(ratios) < 2:
            violations.append(f"too few phases to compare the step rate {name} ({len(ratios)})")
            continue
        print(f"soak: steps per second {name} without clients {' '.join(f'{r:.2f}' for r in quiet)}, with clients "
              f"{' '.join(f'{r:.2f}' for r in loaded)}; each loaded phase over the quiet ones around it: "
              f"{' '.join(f'{r:.3f}' for r in ratios)}; median {statistics.median(ratios):.3f}")
    if len(wall[0]) >= 2 and len(cpu[0]) >= 2:
        w, c = statistics.median(wall[0]), statistics.median(cpu[0])
        if w < 1 - TOLERANCE and c < 1 - TOLERANCE:
            rate_off = True
            violations.append(f"the clients slowed the simulation by {100 * (1 - w):.1f} % (per CPU second it got: "
                              f"{100 * (1 - c):.1f} %; limit {100 * TOLERANCE:.0f} %)")
    if any(kind == "attacked" for _, kind, _ in phases):
        rate_off |= attacked(samples, phases, wall, cpu, violations)
    if rss_before is None or not rss_by_loaded_phase:
        violations.append("no memory samples of the server")
    else:
        peak = max(rss_by_loaded_phase)
        third = max(1, len(rss_by_loaded_phase) // 3)
        early, late = max(rss_by_loaded_phase[:third]), max(rss_by_loaded_phase[-third:])
        print(f"soak: server resident memory {rss_before / 1024:.1f} MiB before clients, peak {peak / 1024:.1f} MiB "
              f"under load; peak of the first loaded phases {early / 1024:.1f} MiB, of the last {late / 1024:.1f} MiB")
        if peak > rss_before + RSS_HEADROOM_KB:
            violations.append(f"the server's memory grew by {(peak - rss_before) / 1024:.1f} MiB under load "
                              f"(limit {RSS_HEADROOM_KB // 1024} MiB)")
        if len(rss_by_loaded_phase) > 1 and late > early + RSS_GROWTH_KB:
            violations.append(f"the server's memory kept growing: {early / 1024:.1f} MiB -> {late / 1024:.1f} MiB "
                              f"(limit +{RSS_GROWTH_KB // 1024} MiB)")
    for v in violations:
        print(f"soak: VIOLATION: {v}")
    if rate_off and all(v.startswith(RATE_VIOLATIONS) for v in violations):
        return 2
    return 1 if violations else 0


def main():
    a = sys.argv[1:]
    if len(a) == 5 and a[0] == "watch":
        return watch(a[1], int(a[2]), int(a[3]), a[4])
    if len(a) == 3 and a[0] == "check":
        return check(a[1], a[2])
    raise SystemExit(__doc__)


if __name__ == "__main__":
    sys.exit(main() or 0)
