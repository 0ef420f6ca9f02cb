#!/usr/bin/env bash
# bench_wall.sh BUILD_DIR [TS] [SECONDS] [VENDOR] — benchmark, not a test: the six-DoF hand in
# wall mode (plant + gateway + one stand-in controller process for all six fingers), then the
# plant's overruns and the gateway's state->actuation latency and loop step time.
# Domain 120, loopback, private network namespace and SCHED_FIFO 20 when root.
set -uo pipefail
if [[ "${1:-}" != "--inside" ]]; then
  if [[ $(id -u) -eq 0 ]] && unshare -n true 2>/dev/null; then exec unshare -n -- bash "$0" --inside "$@"; fi
  exec bash "$0" --inside "$@"
fi
shift
B=$1 TS=${2:-0.01} SEC=${3:-10} V=${4:-fastdds}
[[ $(id -u) -eq 0 ]] && ip link set lo up 2>/dev/null
export DIGITUS_DDS_DOMAIN=120 SKIP_DEFAULT_XML_FILE=1
RT=(); chrt -f 20 true 2>/dev/null && RT=(chrt -f 20)
W=$(mktemp -d /tmp/digitus-stack-bench.XXXXXX); cd "$W" || exit 1
ALL=thumb,index,middle,ring,little,thumb_abduction
"${RT[@]}" "$B/nodes/gateway/digitus-gateway" --dds "$V" --ts "$TS" > gw.log 2>&1 & G=$!
"${RT[@]}" "$B/tests/stack/digitus-stack-commander" --dds "$V" --fingers $ALL --duty 5 > c.log 2>&1 & C=$!
sleep 2
TICKS=$(awk -v s="$SEC" -v t="$TS" 'BEGIN { printf "%d", s / t }')
START=$(date +%s.%N)
CPU0=$(awk '{print $14 + $15}' /proc/$G/stat)
"${RT[@]}" "$B/nodes/plant/digitus-plant" --dds "$V" --ts "$TS" --ticks "$TICKS" --initial-deg 50 --log plant.csv > plant.log 2>&1
CPU1=$(awk '{print $14 + $15}' /proc/$G/stat)
END=$(date +%s.%N)
kill -TERM $G $C; wait $G $C 2>/dev/null
echo "wall mode, Ts $TS s, $SEC s, vendor $V, six fingers"
cat plant.log gw.log | grep stopped
awk -v a="$CPU0" -v b="$CPU1" -v s="$START" -v e="$END" -v hz="$(getconf CLK_TCK)" \
  'BEGIN { printf "gateway CPU: %.1f %% of one core\n", 100 * (b - a) / hz / (e - s) }'
awk -F, 'NR > 1 && $5 !~ /^-?5$/' plant.csv | wc -l | xargs echo "plant rows without a fresh duty:"
rm -rf "$W"
