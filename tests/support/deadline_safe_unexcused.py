#!/usr/bin/env python3
"""deadline_safe_unexcused.py REPORT GATEWAY_LOG PLANT_LOG TS CAP_S

The gateway's SAFE transitions of cause deadline that its CPU watch should have prevented:
those not within 3 Ts after a machine stall longer than 2 Ts + CAP_S (the deadline plus the
most credit a tick may get: a stop that long goes SAFE by design). Prints their count, then
one line per transition. The stall list is the launcher's stall watch (REPORT "machine"), the
tick times the plant's (PLANT_LOG: "tick 0 due at N ns"), the transitions the gateway's log
("finger F: mode 1 -> 2 (cause deadline) at tick T")."""
import json
import re
import sys


def main():
    report, gw_log, plant_log = sys.argv[1:4]
    ts, cap = float(sys.argv[4]), float(sys.argv[5])
    r = json.load(open(report))
    m = re.search(r"tick 0 due at (\d+) ns", open(plant_log).read())
    if not m:
        sys.exit(f"{plant_log}: no 'tick 0 due at N ns' line")
    tick0_ns = int(m.group(1))
    # The stalls' t_s count from the launcher's start; an incident carries both clocks.
    incidents = r.get("incidents") or []
    if not incidents and r["machine"]["stalls"]:
        sys.exit(f"{report}: stalls but no incident to place them on CLOCK_MONOTONIC")
    start_ns = incidents[0]["t_ns"] - incidents[0]["t_s"] * 1e9 if incidents else 0
    long_ms = (2 * ts + cap) * 1e3
    stops = [(start_ns + s["t_s"] * 1e9, s["ms"] * 1e6)
             for s in r["machine"]["stalls"] if s["ms"] > long_ms]
    bad = []
    for f, tick in re.findall(r"finger (\S+): mode 1 -> 2 \(cause deadline\) at tick (\d+)",
                              open(gw_log).read()):
        t = tick0_ns + int(tick) * ts * 1e9
        if not any(due <= t <= due + ms + 3 * ts * 1e9 for due, ms in stops):
            bad.append(f"{f} at tick {tick}")
    print(len(bad))
    for b in bad:
        print(b)


main()
