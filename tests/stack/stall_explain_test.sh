#!/usr/bin/env bash
# stall_explain_test.sh STALL_WATCH — digitus-stack-stall-watch explain against cases worked by
# hand (Ts = 10 ms, tick 0 at 0 ns): one 8 ms stall of CPU 0 at 1.000 s (tick 100), then a
# 12 ms stall of CPU 1 at 3.000 s (tick 300).
#  - a miss needs a stall >= Ts/2 = 5 ms that overlaps [state - 2 Ts, state + 2 Ts] for the
#    state of tick K-1 or K: gap 100 and gap 101 (states at 0.99/1.00 s and 1.00/1.01 s) yes;
#    gap 103 (states 1.02/1.03 s: 1.02 - 0.02 = 1.000 <= 1.008) yes; gap 105 (1.04 - 0.02 =
#    1.02 > 1.008) no; gap 200 no.
#  - a SAFE needs a stall >= Ts = 10 ms within 3 Ts before the state of K+1: safe 100 (the 8 ms
#    stall) no; safe 300 (t = 3.01 s, stall 3.000-3.012) yes; safe 304 (3.05 - 0.03 = 3.02 >
#    3.012) no.
# Then: a watch that was not SCHED_FIFO 99 explains nothing; bad input exits 2.
set -uo pipefail
SW=$1
W=$(mktemp -d /tmp/digitus-stall-explain.XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
printf 'conclusive 1\n0 1000000000 1008000000\n1 3000000000 3012000000\n' > "$W/s.txt"
printf 'gap 100\ngap 101\ngap 103\ngap 105\ngap 200\nsafe 100\nsafe 300\nsafe 304\n' > "$W/in.txt"
"$SW" explain --stalls "$W/s.txt" --t0-ns 0 --ts 0.01 < "$W/in.txt" > "$W/out.txt" || fail "rc $?"
cat "$W/out.txt"
want='gap 100: explained by a machine stall
gap 101: explained by a machine stall
gap 103: explained by a machine stall
gap 105: NOT explained
gap 200: NOT explained
safe 100: NOT explained
safe 300: explained by a machine stall
safe 304: NOT explained
machine stalls: 2; unexplained 4 of 8'
[[ $(cat "$W/out.txt") == "$want" ]] || fail "explain did not give the worked answers"
sed -i 's/conclusive 1/conclusive 0/' "$W/s.txt"
"$SW" explain --stalls "$W/s.txt" --t0-ns 0 --ts 0.01 < "$W/in.txt" > "$W/out.txt" || fail "rc $?"
grep -q 'unexplained 8 of 8' "$W/out.txt" || fail "a watch without SCHED_FIFO 99 explained something"
for bad in 'gap x' 'gap 0' 'late 5' 'gap 5 6'; do
  echo "$bad" | "$SW" explain --stalls "$W/s.txt" --t0-ns 0 --ts 0.01 > /dev/null 2> "$W/err.txt"
  rc=$?
  [[ $rc -eq 2 ]] && grep -q "stdin:1: wanted 'gap K' or 'safe K'" "$W/err.txt" ||
    fail "input '$bad': rc $rc, $(cat "$W/err.txt")"
done
printf 'conclusive 1\n0 5 3\n' > "$W/bad.txt"
echo "gap 5" | "$SW" explain --stalls "$W/bad.txt" --t0-ns 0 --ts 0.01 > /dev/null 2> "$W/err.txt"
[[ $? -eq 2 ]] && grep -q "bad.txt:2: wanted 'cpu due_ns woke_ns'" "$W/err.txt" || fail "a stall that woke before it was due: $(cat "$W/err.txt")"
echo "ok: worked cases, a hint explains nothing, bad input exit 2"
