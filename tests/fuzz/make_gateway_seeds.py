#!/usr/bin/env python3
"""Writes the seed event streams of the gateway_command fuzz target (fuzz_gateway_command.cpp
decodes them) into corpus/gateway_command/. Run again after changing the decoding."""
import os

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "gateway_command")

NAN, INF, OVER = 14, 15, 9   # indices of the duty table: NaN, +inf, 100.000001


def config(lockstep, active=0, recover=5, rate=100, limit=100, calib=False):
    flags = (1 if lockstep else 0) | 2 | (16 if calib else 0)
    b = [flags, active, limit - 1, rate, 2, 0, recover - 1]
    if calib:
        b += [6] * 6                       # 1.3 deg per count
    return bytes(b)


def tick(how=0, counts=(20, 40, 40, 40, 40, 20)):
    return bytes([0, how]) + bytes(counts)


def cmd(finger, duty_byte=160, dt=0, seq=0, controller=0, writer=1):
    who = finger | (controller << 3) | (writer << 5)
    return bytes([2, who, dt + 4, seq, duty_byte])


def wait(sixteenths=8):
    return bytes([7, sixteenths])


def run(ticks, fingers=range(6), duty=160, skip=()):
    out = b""
    for k in range(ticks):
        out += tick()
        for f in fingers:
            if (k, f) not in skip:
                out += cmd(f, duty)
        out += wait()
    return out


seeds = {
    "lockstep_all_fingers": config(True) + run(30),
    "wall_dead_controller_recovers": config(False) + run(10) + tick() + wait(100) + tick() + wait(60)
    + run(12),
    "estop_latch_release": config(True, recover=3) + run(5) + bytes([5, 1]) + run(4) + bytes([5, 0])
    + run(6),
    "rogue_commands": config(False) + run(3) + tick()
    + cmd(1, NAN) + cmd(1, INF) + cmd(1, OVER) + cmd(1, 200)  # not finite, out of range
    + cmd(1, 160, dt=2) + cmd(1, 160, dt=-3)                  # future, stale
    + cmd(2, 160, seq=210) + cmd(2, 160, seq=240)             # duplicate, seq going back
    + cmd(3, 160, controller=1, writer=2) + cmd(6, 160) + cmd(7, 160) + wait() + run(3),
    "plant_restart_liveliness": config(True, calib=True, rate=10, limit=60) + run(8)
    + tick(how=240) + run(4) + bytes([6, 1]) + wait(40) + run(8),
    "partial_hand": config(False, active=0b000110) + run(10, fingers=(1, 2)) + cmd(0) + cmd(4),
}

os.makedirs(OUT, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(OUT, name + ".bin"), "wb") as f:
        f.write(data)
    print(name, len(data))
