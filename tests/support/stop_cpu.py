#!/usr/bin/env python3
"""stop_cpu.py CPU [--start S] [--every S] [--for MS] [--count N]

A vCPU stop as the guest sees it, made on purpose: a SCHED_FIFO 99 process pinned to CPU
spins there for --for milliseconds, --count times, --every seconds apart, the first --start
seconds from now. Nothing of the stack (real-time priorities below 99) runs on that CPU
meanwhile, and the SCHED_FIFO 99 watch threads on it (the launcher's stall watch, the
gateway's CPU watch) wake only after it, as after a host's stop. Unlike
tests/support/freeze_nodes.py (SIGSTOP to processes) it stops a CPU, not processes: a node
pinned there waits, one elsewhere runs on. Prints each stop's measured length and a summary
line `stops N p50 X ms max Y ms`. Exit 77 where SCHED_FIFO 99 or the CPU is not available.
"""
import argparse
import os
import statistics
import sys
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cpu", type=int)
    ap.add_argument("--start", type=float, default=3.0)
    ap.add_argument("--every", type=float, default=0.5)
    ap.add_argument("--for", dest="length_ms", type=float, default=4.0)
    ap.add_argument("--count", type=int, default=10)
    a = ap.parse_args()
    if a.length_ms <= 0 or a.length_ms > 100 or a.every <= 0 or a.count < 1 or a.start < 0:
        print("stop_cpu.py: --for in (0, 100] ms, --every > 0, --count >= 1, --start >= 0",
              file=sys.stderr)
        return 2
    fifo, other = os.sched_param(99), os.sched_param(0)
    try:
        os.sched_setaffinity(0, {a.cpu})
        os.sched_setscheduler(0, os.SCHED_FIFO, fifo)
        os.sched_setscheduler(0, os.SCHED_OTHER, other)
    except (OSError, ValueError) as e:
        print(f"SKIP: cannot run at SCHED_FIFO 99 on CPU {a.cpu}: {e}")
        return 77
    # SCHED_FIFO 99 only while a stop lasts: the rest (sleeping, printing, the interpreter's
    # exit, which takes milliseconds) must not stop the CPU too.
    time.sleep(a.start)
    lengths = []
    for i in range(a.count):
        if i:
            time.sleep(a.every)
        os.sched_setscheduler(0, os.SCHED_FIFO, fifo)
        t0 = time.monotonic_ns()
        end = t0 + int(a.length_ms * 1e6)
        while time.monotonic_ns() < end:
            pass
        t1 = time.monotonic_ns()
        os.sched_setscheduler(0, os.SCHED_OTHER, other)
        lengths.append((t1 - t0) / 1e6)
        print(f"stop {i + 1}: CPU {a.cpu} for {lengths[-1]:.2f} ms", flush=True)
    print(f"stops {len(lengths)} p50 {statistics.median(lengths):.2f} ms max {max(lengths):.2f} ms",
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
