"""Offline: when each candidate stall rule would fire on the traces of round 8's protocol (trace.py): up to its
firing a run with the rule is that run step for step. Prints per trace file the seeds that fire and the mean
firing step as a fraction of the settling's steps.

    python benchmarks/results/r10_stall10/rules.py trace_*.json
"""
import json
import math
import sys

import numpy as np


def settling(trace, ufr=5e-3, ker=1e-3, sse=0.05):
    ph, out = 0, []
    for s, u, k, e, n in trace:
        err = e if n > 0 else math.inf
        if ph == 0 and err < 0.5:
            ph = 1
        if ph == 1 and err < sse:
            ph = 2
        if ph == 2:
            out.append((s, max(u / ufr, k / ker)))
    return out


def lowest(n):  # round 9: n checks in a row without a new all-time lowest
    def rule(ms):
        best, since = math.inf, 0
        for i, m in enumerate(ms):
            if m < best:
                best, since = m, 0
            else:
                since += 1
                if since >= n:
                    return i
    return rule


def window(n, delta=0.0):  # the lowest of the last n checks not below (1 - delta) x the lowest of the n before
    def rule(ms):
        for i in range(2 * n - 1, len(ms)):
            if min(ms[i - n + 1:i + 1]) >= (1 - delta) * min(ms[i - 2 * n + 1:i - n + 1]):
                return i
    return rule


def armed(n):  # round 9's rule counted only from the first check below the settling's first value
    def rule(ms):
        best, since, on = math.inf, 0, False
        for i, m in enumerate(ms):
            on = on or (i > 0 and m < ms[0])
            if not on:
                continue
            if m < best:
                best, since = m, 0
            else:
                since += 1
                if since >= n:
                    return i
    return rule


def relative(n, delta):  # a new lowest only if below (1 - delta) x the lowest
    def rule(ms):
        best, since = math.inf, 0
        for i, m in enumerate(ms):
            if m < (1 - delta) * best:
                best, since = m, 0
            else:
                since += 1
                if since >= n:
                    return i
    return rule


def peak(n, delta=0.0):  # round 9's rule, the lowest restarted at every new highest of the settling
    def rule(ms):
        best, since, top = math.inf, 0, -math.inf
        for i, m in enumerate(ms):
            if m > top:
                top, best, since = m, m, 0
            elif m < (1 - delta) * best:
                best, since = m, 0
            else:
                since += 1
                if since >= n:
                    return i
    return rule


RULES = {"lowest20": lowest(20), "lowest40": lowest(40), "lowest100": lowest(100), "armed20": armed(20),
         "win20": window(20), "win40": window(40), "peak20": peak(20), "peak20d.01": peak(20, 0.01),
         "peak20d.02": peak(20, 0.02), "peak20d.05": peak(20, 0.05), "peak20d.1": peak(20, 0.1),
         "peak30d.05": peak(30, 0.05), "peak40d.05": peak(40, 0.05)}
if __name__ == "__main__":
    print(f"{'file':28s} " + " ".join(f"{k:>13s}" for k in RULES))
    for f in sys.argv[1:]:
        d = json.load(open(f))
        cells = []
        for name, rule in RULES.items():
            fired, fr = 0, []
            for r in d["runs"]:
                st = settling(r["trace"])
                i = rule([m for _, m in st]) if st else None
                if i is not None and (not r["converged"] or st[i][0] < r["steps"]):
                    fired += 1
                    fr.append((st[i][0] - st[0][0] + 100) / max(r["steps"] - st[0][0] + 100, 1))
            cells.append(f"{fired:2d}/{len(d['runs']):2d} {np.mean(fr) if fr else float('nan'):5.2f}   ")
        print(f"{f.split('/')[-1]:28s} " + " ".join(f"{c:>13s}" for c in cells))
