#!/usr/bin/env python3
"""freeze_nodes.py PARENT_PID [--start S] [--every S] [--for MS] [--count N] [--only NAMES]

A machine stall, made on purpose: every descendant of PARENT_PID (the launcher's nodes, not
the launcher, whose monitor keeps running and whose stall watch therefore excuses nothing) is
stopped with SIGSTOP for --for milliseconds, --count times, --every seconds apart, the first
--start seconds from now. On a shared VM the hypervisor does the same to the whole machine
(CI saw 68 stalls over 2 ms in 10 s, up to 7.7 ms, both CPUs at once); the stack must hold
through them with its 2 Ts deadline. Prints each freeze's measured length and a summary line
`freezes N p50 X ms max Y ms`; SIGCONT to every process it stopped on any exit.
--only a,b: only the descendants whose executable's name (/proc/PID/comm, 15 characters) is
one of these: a stall of the control side while the hand side goes on ticking.
"""
import argparse
import os
import signal
import statistics
import sys
import time


def comm(pid):
    try:
        with open(f"/proc/{pid}/comm") as f:
            return f.read().strip()
    except OSError:
        return ""


def descendants(root):
    children = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        ppid = int(stat[stat.rindex(")") + 2:].split()[1])
        children.setdefault(ppid, []).append(int(d))
    out, todo = [], [root]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("parent", type=int)
    ap.add_argument("--start", type=float, default=3.0)
    ap.add_argument("--every", type=float, default=0.5)
    ap.add_argument("--for", dest="length_ms", type=float, default=8.0)
    ap.add_argument("--count", type=int, default=10)
    ap.add_argument("--only", default="")
    a = ap.parse_args()
    only = {n[:15] for n in a.only.split(",") if n}
    if a.length_ms <= 0 or a.every <= 0 or a.count < 1 or a.start < 0:
        print("freeze_nodes.py: --for, --every > 0, --count >= 1, --start >= 0", file=sys.stderr)
        return 2
    stopped = []

    def resume(*_):
        for p in stopped:
            try:
                os.kill(p, signal.SIGCONT)
            except ProcessLookupError:
                pass
        stopped.clear()

    def bye(*_):
        resume()
        sys.exit(1)

    signal.signal(signal.SIGTERM, bye)
    signal.signal(signal.SIGINT, bye)
    lengths = []
    t_next = time.monotonic() + a.start
    try:
        for i in range(a.count):
            time.sleep(max(0.0, t_next - time.monotonic()))
            t_next += a.every
            pids = [p for p in descendants(a.parent) if not only or comm(p) in only]
            t0 = time.monotonic()
            for p in pids:
                try:
                    os.kill(p, signal.SIGSTOP)
                    stopped.append(p)
                except ProcessLookupError:
                    pass
            time.sleep(a.length_ms * 1e-3)
            t1 = time.monotonic()
            resume()
            lengths.append((t1 - t0) * 1e3)
            print(f"freeze {i + 1}: {len(pids)} processes, {lengths[-1]:.2f} ms", flush=True)
    finally:
        resume()
    print(f"freezes {len(lengths)} p50 {statistics.median(lengths):.2f} ms "
          f"max {max(lengths):.2f} ms", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
