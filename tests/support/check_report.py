#!/usr/bin/env python3
"""check_report.py REPORT [rules]: the stack tests' one judgement of a digitus-launch report
(tests/launch run_launch.sh, tests/security run_security.sh, tests/boards run_boards.sh).

Per finger, from the report's "fingers" (tools/digitus-launch monitor.cpp):
  --fingers N      exactly N fingers in the report (default 6)
  --max-safe N     at most N ACTIVE->SAFE transitions per finger outside machine stalls
                   (safe_transitions - safe_transitions_in_stalls; default 0). A machine stall is a
                   CPU that did not run at all (the launcher's StallWatch, docs/realtime.md); the
                   start-up and the end are counted apart by the monitor already.
  --max-miss N     at most N deadline misses per finger outside machine stalls and the start-up
  --max-rmse X, --max-err X   tracking tolerances (deg)
  --tracking       energy and tracking samples known for every finger
  --min-states N   at least N FingerStates seen over all fingers
  --no-restarts    no node restarted
  --no-critical    no critical failure
  --latency NAME   latency_us.NAME has a median (repeatable)
Prints one line per rule that failed ("FAIL: ...") and a summary line; exit 0 when every rule
holds, 1 when one does not, 2 for a report that cannot be read or bad arguments.
"""
import argparse
import json
import math
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report")
    ap.add_argument("--fingers", type=int, default=6)
    ap.add_argument("--max-safe", type=int, default=0)
    ap.add_argument("--max-miss", type=int)
    ap.add_argument("--max-rmse", type=float)
    ap.add_argument("--max-err", type=float)
    ap.add_argument("--tracking", action="store_true")
    ap.add_argument("--min-states", type=int)
    ap.add_argument("--no-restarts", action="store_true")
    ap.add_argument("--no-critical", action="store_true")
    ap.add_argument("--latency", action="append", default=[])
    a = ap.parse_args()
    try:
        with open(a.report) as f:
            r = json.load(f)
        fingers = r["fingers"]
        if not isinstance(fingers, dict):
            raise ValueError("'fingers' is not an object")
    except (OSError, ValueError, KeyError) as e:
        print(f"check_report: {a.report}: not a digitus-launch report: {e}", file=sys.stderr)
        return 2

    bad = []
    if len(fingers) != a.fingers:
        bad.append(f"{len(fingers)} fingers in the report ({sorted(fingers)}), wanted {a.fingers}")
    n = lambda v: 0 if v is None else v  # noqa: E731
    safe_all = stall_safe = miss_all = stall_miss = states = 0
    for name, f in sorted(fingers.items()):
        safe, ssafe = n(f.get("safe_transitions")), n(f.get("safe_transitions_in_stalls"))
        miss, smiss = n(f.get("deadline_misses")), n(f.get("deadline_misses_in_stalls"))
        safe_all, stall_safe, miss_all, stall_miss = (safe_all + safe, stall_safe + ssafe,
                                                      miss_all + miss, stall_miss + smiss)
        states += n(f.get("states"))
        if safe - ssafe > a.max_safe:
            bad.append(f"{name} went SAFE {safe} times, {ssafe} in machine stalls "
                       f"(allowed {a.max_safe} outside them)")
        if a.max_miss is not None and miss - smiss > a.max_miss:
            bad.append(f"{name}: {miss} deadline misses, {smiss} in machine stalls "
                       f"(allowed {a.max_miss} outside them); first: {f.get('deadline_miss_ticks', [])[:5]}")
        for key, limit in (("rmse", a.max_rmse), ("max_abs_error", a.max_err)):
            v = f.get(key)
            if limit is not None and (v is None or not math.isfinite(v) or v > limit):
                bad.append(f"{name} {key} {v} > {limit}")
        if a.tracking:
            if f.get("energy_j") is None:
                bad.append(f"{name} energy unknown")
            if f.get("iae") is None:
                bad.append(f"{name} no tracking samples")
    if a.min_states is not None and states < a.min_states:
        bad.append(f"only {states} FingerStates seen, wanted at least {a.min_states}")
    if a.no_restarts:
        for node, v in sorted(r.get("nodes", {}).items()):
            if isinstance(v, dict) and n(v.get("restarts")) > 0:
                bad.append(f"node {node} restarted {v['restarts']} times")
    if a.no_critical and r.get("critical_failures"):
        bad.append(f"critical failures: {r['critical_failures']}")
    for lat in a.latency:
        v = (r.get("latency_us") or {}).get(lat) or {}
        if v.get("p50") is None:
            bad.append(f"latency_us.{lat} not measured")
        else:
            print(f"{lat}: p50 {v['p50']:.0f} us, p99 {v.get('p99', float('nan')):.0f} us "
                  f"(n={v.get('count')})")
    stalls = r.get("machine") or {}
    print(f"report {a.report}: {len(fingers)} fingers, {states} states, SAFE {safe_all} "
          f"({stall_safe} in machine stalls), deadline misses {miss_all} ({stall_miss} in machine "
          f"stalls), machine stalls {stalls.get('count')} (max {stalls.get('max_ms')} ms), "
          f"incidents {r.get('incident_count')}")
    for b in bad:
        print(f"FAIL: {b}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
