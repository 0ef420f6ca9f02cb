# stall_rules.sh — the launcher's machine-stall rules for the stack scripts that start their
# processes without the launcher (tests/stack run_stack.sh, run_restart.sh). Source it after
# dds_isolation.sh; needs STALL_WATCH (digitus-stack-stall-watch) and a wall-clock plant whose
# log is plant.log (it logs when its tick 0 was due: the grid of every later tick).
#
#   stall_watch_start TS        the watch (SCHED_FIFO 99 per CPU when root) for the run
#   plant_t0                    CLOCK_MONOTONIC ns at which the plant's tick 0 was due
#   safe_lines FINGER           "safe K" for every SAFE transition of FINGER in gw.log
#   stall_judge FINGER FILE     stops the watch; every "gap K" / "safe K" line of FILE must be
#                               explained by a machine stall (launch::miss_in_stall,
#                               launch::safe_in_stall), else the test fails
stall_watch_start() {
  STALL_TS=$1
  start stalls.log "$STALL_WATCH" watch --ts "$STALL_TS" --out stalls.txt
  SW=$LAST
  wait_for_line stalls.log "watching" 10 || exit 1
}

plant_t0() {
  local t0
  t0=$(sed -n 's/.*wall clock: tick 0 due at \([0-9]*\) ns.*/\1/p' plant.log)
  [[ -n $t0 ]] || { echo "FAIL: the plant did not log its tick grid" >&2; exit 1; }
  echo "$t0"
}

safe_lines() {
  local f=$1 n
  n=$(sed -n "s/.*finger $f: mode [01] -> 2 .* at tick \([0-9]*\)$/safe \1/p" gw.log | tee safe_lines.txt | wc -l)
  # Every SAFE line of the finger was read (a changed log format must fail here, not pass).
  [[ $(grep -c "finger $f: mode [01] -> 2" gw.log) -eq $n ]] ||
    { echo "FAIL: a SAFE line of $f in gw.log without its tick" >&2; exit 1; }
  cat safe_lines.txt
}

stall_judge() {
  local f=$1 judged=$2 t0
  kill -TERM "$SW"; wait "$SW" || { echo "FAIL: the stall watch failed"; exit 1; }
  t0=$(plant_t0) || exit 1
  "$STALL_WATCH" explain --stalls stalls.txt --t0-ns "$t0" --ts "$STALL_TS" < "$judged" > explained.txt ||
    { echo "FAIL: stall explain failed"; exit 1; }
  grep -v ': explained' explained.txt
  # Each stall: its CPU, when (s from the plant's tick 0, and that tick) and how long.
  awk -v t0="$t0" -v ts="$STALL_TS" 'NR > 1 { printf "stall: cpu %d at %.3f s (tick %d), %.1f ms\n", $1, ($2 - t0) * 1e-9, ($2 - t0) * 1e-9 / ts, ($3 - $2) * 1e-6 }' stalls.txt
  echo "$f: $(grep -c '^gap' "$judged") gaps, $(grep -c '^safe' "$judged") SAFE; $(grep -c ': explained' explained.txt) of them a machine stall explains"
  ! grep -q 'NOT explained' explained.txt ||
    { echo "FAIL: $f was affected: a gap or SAFE no machine stall explains"; exit 1; }
}
