#!/bin/bash
# bench_join.sh — how long a participant joining a running loop waits for its first sample.
#
#   bash bench/bus/bench_join.sh BUILD_DIR [JOINS] [VENDORS] [TOPICS]
#
# For each vendor and topic: `digitus-topic pub TOPIC --rate 100` runs, and JOINS times a fresh
# `digitus-topic echo TOPIC --count 1` is started and timed from its start to its exit (process
# start, participant creation, discovery, first sample). Prints the sorted times and the median,
# the largest and how many took over 1 s. Defaults: 30 joins, fastdds,cyclonedds,
# finger/state (best effort) and plant/encoder (reliable). In a private network namespace when
# root (tests/support/dds_isolation.sh), domain 78. A benchmark: it prints, it asserts nothing.
# Why it exists: docs/realtime.md "Start order and late joiners".
source "$(dirname "$0")/../../tests/support/dds_isolation.sh" "$@"; shift
BUILD=$(cd "${1:?usage: bench_join.sh BUILD_DIR [JOINS] [VENDORS] [TOPICS]}" && pwd)
JOINS=${2:-30}
IFS=, read -r -a VENDORS <<< "${3:-fastdds,cyclonedds}"
IFS=, read -r -a TOPICS <<< "${4:-finger/state,plant/encoder}"
TOPIC_TOOL=$BUILD/tools/digitus-topic/digitus-topic
[[ -x $TOPIC_TOOL ]] || { echo "bench_join.sh: $TOPIC_TOOL not found (build first)"; exit 2; }
[[ $JOINS =~ ^[1-9][0-9]*$ ]] || { echo "bench_join.sh: JOINS '$JOINS': a positive integer"; exit 2; }
isolation_enter 78 join

message() {  # the smallest valid sample of a topic
  case $1 in
    finger/state) echo '{"finger":1}' ;;
    plant/encoder) echo '{"counts":[1,2,3,4,5,6]}' ;;
    *) echo '{}' ;;
  esac
}

for v in "${VENDORS[@]}"; do
  for t in "${TOPICS[@]}"; do
    "$TOPIC_TOOL" --dds "$v" pub "$t" "$(message "$t")" --rate 100 --count 0 > pub.log 2>&1 &
    PUB=$!
    PIDS+=("$PUB")
    sleep 2
    kill -0 "$PUB" 2>/dev/null || { cat pub.log; echo "bench_join.sh: the $v publisher of $t exited"; exit 2; }
    times=()
    for ((i = 0; i < JOINS; ++i)); do
      t0=$(date +%s%N)
      timeout 10 "$TOPIC_TOOL" --dds "$v" echo "$t" --count 1 > /dev/null 2>&1
      rc=$?
      t1=$(date +%s%N)
      if [[ $rc -eq 0 ]]; then times+=($(((t1 - t0) / 1000000))); else times+=(timeout); fi
    done
    kill "$PUB" 2>/dev/null
    wait "$PUB" 2>/dev/null
    printf '%s\n' "${times[@]}" | sort -n | awk -v v="$v" -v t="$t" '
      { if ($1 == "timeout") { lost++ } else { x[n++] = $1; if ($1 > 1000) slow++ } }
      END {
        line = ""; for (i = 0; i < n; i++) line = line " " x[i]
        med = n ? (n % 2 ? x[int(n / 2)] : (x[n / 2 - 1] + x[n / 2]) / 2) : "-"
        printf "%-10s %-14s joins %d  median %s ms  max %s ms  over 1 s %d  no sample in 10 s %d\n",
               v, t, n + lost, med, n ? x[n - 1] : "-", slow, lost
        printf "  first sample after (ms):%s\n", line
      }'
  done
done
