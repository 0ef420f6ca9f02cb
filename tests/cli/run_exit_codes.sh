#!/usr/bin/env bash
# run_exit_codes.sh BUILD_DIR — the exit-code rule (README "Exit codes": 0 ok, 2 bad input or
# usage, 1 failure at run time) and the error style ("<tool>: error: <what>", naming the flag,
# file, line or field), for bad input given to every tool and node, one row per case.
# Nothing here joins a DDS domain: every case fails before a participant exists (or uses
# --print-config).
set -uo pipefail
B=$1
cd "$(mktemp -d)" || exit 1
fail=0
# expect CODE REGEX COMMAND...: runs COMMAND, checks its exit code and that stderr+stdout
# match REGEX (grep -E).
expect() {
  local code=$1 re=$2
  shift 2
  local out rc
  out=$(timeout 20 "$@" 2>&1 </dev/null)
  rc=$?
  if [[ $rc -ne $code ]] || ! grep -qE -- "$re" <<<"$out"; then
    echo "FAIL: $* -> exit $rc (wanted $code), output:"
    echo "$out" | head -5 | sed 's/^/    /'
    echo "    (wanted /$re/)"
    fail=1
  else
    echo "ok: exit $rc: $*"
  fi
}
G=$B/nodes/gateway/digitus-gateway P=$B/nodes/plant/digitus-plant
T=$B/nodes/trajectory/digitus-trajectory F=$B/nodes/finger/digitus-finger
SIM=$B/tools/digitus-sim/digitus-sim ID=$B/tools/digitus-ident/digitus-ident
TOPIC=$B/tools/digitus-topic/digitus-topic TRAIN=$B/tools/digitus-train/digitus-train
EMG=$B/nodes/emg_source/digitus-emg-source INTENT=$B/nodes/intent/digitus-intent
# Command-line numbers are checked by the same validator as their YAML twins.
expect 2 "digitus-gateway: error: --ts 0: .*'ts' out of range; allowed: 0.0001..1 s" "$G" --ts 0 --print-config
expect 2 "--ts -1: .*'ts' out of range" "$G" --ts -1 --print-config
expect 2 "--ts nan: .*'ts' out of range" "$G" --ts nan --print-config
printf 'ts: 0\n' > gw.yaml
expect 2 "gw.yaml.*'ts' out of range; allowed: 0.0001..1 s" "$G" --config gw.yaml --print-config
expect 2 "digitus-plant: error: --duration -5: .*'duration_s' out of range" "$P" --duration -5 --print-config
expect 2 "digitus-plant: error: --ticks: must be >= 0, got -3" "$P" --ticks -3 --print-config
expect 2 "digitus-plant: error: --ts 0: " "$P" --ts 0 --print-config
expect 2 "digitus-trajectory: error: --ts 0: .*ts = 0" "$T" --ts 0 --print-config
expect 2 "digitus-finger: error: --ts 0: " "$F" --finger index --ts 0 --print-config
expect 2 "digitus-gateway: error: .*--bogus" "$G" --bogus
expect 0 "Usage|usage" "$G" --help
# A usage error is 2 for every tool (CLI11's own codes were 104-109).
expect 2 "digitus-sim: error: .*--no-such-flag" "$SIM" --no-such-flag
expect 2 "digitus-ident: error: " "$ID" --data
expect 2 "digitus-train: error: .*--bogus" "$TRAIN" --bogus
expect 2 "digitus-emg-source: error: --duration -5.*>= 0" "$EMG" --duration -5 --print-config
expect 2 "digitus-emg-source: error: --duration nan" "$EMG" --duration nan --print-config
expect 2 "digitus-emg-source: error: --seed: must be >= 0, got -1" "$EMG" --seed -1 --print-config
expect 2 "digitus-emg-source: error: .*rate_hz must be >= 0" "$EMG" --rate nan --print-config
expect 2 "digitus-emg-source: error: .*electrode_shift must be a finite" "$EMG" --electrode-shift inf --print-config
expect 2 "digitus-intent: error: .*reject_below must be in \\[0, 1\\], got nan" "$INTENT" --reject-below nan --print-config
expect 2 "digitus-intent: error: .*strength must be >= 0" "$INTENT" --strength -1 --print-config
# Model files refuse unknown keys, naming the key and the allowed ones.
"$SIM" --scenario seed-ramp --controllers gpc --model linear --model-out m.json >/dev/null 2>&1
sed 's/"integrating"/"integratng"/' m.json > typo.json
expect 2 "unknown field \"integratng\"; allowed: .*integrating" "$F" --finger index --model typo.json --ts 0.01 --dds fake
# A result that is not finite is a failure at run time (1), naming what diverged.
printf 't,u,y\n' > flat.csv
for i in $(seq 0 399); do printf '%s,5,%s\n' "$(awk -v i=$i 'BEGIN{printf "%.2f", i*0.01}')" "$i" >> flat.csv; done
expect 1 "digitus-ident: error: identification gave non-finite results" "$ID" --data flat.csv --method n4sid
# A UTF-8 BOM (as spreadsheet programs write it) is read; an error shows invisible bytes.
printf '\xEF\xBB\xBFt,u,y\n' > bom.csv; tail -n +2 flat.csv >> bom.csv
expect 1 "non-finite" "$ID" --data bom.csv --method n4sid
printf 't,u,y\n0,1,\xC2\xA0\n' > nbsp.csv
expect 2 "nbsp.csv:2:5: column 'y' \\(field 3\\): '\\\\xC2\\\\xA0' is not a number" "$ID" --data nbsp.csv
# digitus-topic never aborts; the bus flags go before or after the subcommand.
expect 2 "digitus-topic: error: .*not valid JSON" "$TOPIC" --dds fake pub finger/command '{"duty_pct": 1e999}'
expect 2 "digitus-topic: error: .*unknown topic 'no/such'" "$TOPIC" echo no/such --dds fake --domain 7
expect 1 "no rate measured on finger/state before the timeout" "$TOPIC" hz finger/state --dds fake --timeout 1.5
exit $fail
