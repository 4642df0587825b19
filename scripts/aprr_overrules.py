#!/usr/bin/env python3
"""Where APRR's learned policy overrules the rules, and whether it helps there.

Usage: scripts/aprr_overrules.py APRR_RUN RULE_RUN [--bins 4]

Both are `aprr eval` run directories on the same episodes (APRR's with the `mixture` record in
its episodes.jsonl). The episodes are split into equal bins by the share of APRR's steps whose
executed action differs from Rule*'s choice; per bin: that share's range, the mean lambda, both
SRs and their difference, and the episodes each ends at the step limit. Standard library only.
"""

import argparse
import json
import statistics
from pathlib import Path


def load(run):
    lines = (Path(run) / "episodes.jsonl").read_text().splitlines()
    return {e["episode"]: e for e in map(json.loads, lines)}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("aprr_run")
    p.add_argument("rule_run")
    p.add_argument("--bins", type=int, default=4)
    a = p.parse_args()
    aprr, rule = load(a.aprr_run), load(a.rule_run)
    both = [e for e in aprr if e in rule and "mixture" in aprr[e]]
    if not both:
        raise SystemExit("no shared episodes with a mixture record")
    both.sort(key=lambda e: aprr[e]["mixture"]["overrule_share"])
    print(f"{len(both)} episodes in both, {a.bins} bins by APRR's overrule share\n")
    print("| overrule share | mean lambda | APRR SR | Rule* SR | difference | step limit APRR / Rule* |")
    print("|---|---|---|---|---|---|")
    n = len(both)
    for i in range(a.bins):
        b = both[i * n // a.bins:(i + 1) * n // a.bins]
        share = [aprr[e]["mixture"]["overrule_share"] for e in b]
        lam = statistics.mean(aprr[e]["mixture"]["mean_lambda"] for e in b)
        sr_a = 100 * sum(aprr[e]["success"] for e in b) / len(b)
        sr_r = 100 * sum(rule[e]["success"] for e in b) / len(b)
        limit_a = sum(aprr[e]["end_reason"] == "max_steps" for e in b)
        limit_r = sum(rule[e]["end_reason"] == "max_steps" for e in b)
        print(
            f"| {min(share):.2f}-{max(share):.2f} | {lam:.2f} | {sr_a:.1f} | {sr_r:.1f} "
            f"| {sr_a - sr_r:+.1f} | {limit_a} / {limit_r} |"
        )


if __name__ == "__main__":
    main()
