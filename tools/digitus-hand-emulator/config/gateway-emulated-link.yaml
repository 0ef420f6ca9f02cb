# The gateway's link budget for the emulated Ability Hand (digitus-hand-emulator on a
# pseudo-terminal), docs/hardware.md "Link budget". On a pty both directions go through the
# kernel's tty flip-buffer work, a normal-priority kernel worker that the nodes' real-time
# priorities do not cover: measured on the shared 2-core machine, both ends at SCHED_FIFO,
# four command frames reached the emulator at once after 41 ms (a pipe under the same load:
# 0.13 ms at most). 10 missing replies in a row (100 ms at Ts = 10 ms) is above that stall
# with margin and below the hand's own 300 ms API watchdog, so a dead link is still reported
# before the hand stops by itself. A real hand: measure first (docs/hardware.md).
ability_hand: {link_timeout_ts: 10}
