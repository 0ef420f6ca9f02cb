# dds_isolation.sh — the hermetic frame of every multi-process DDS test script. Source it as
# the script's first command, passing the script's arguments, then `shift`:
#
#   source "$(dirname "$0")/../support/dds_isolation.sh" "$@"; shift
#   DOMAIN=$1 ...
#   isolation_enter "$DOMAIN" name     # lo up, clean DDS env, scratch cwd, cleanup on exit
#
# It re-runs the script in a private network namespace with only loopback when root
# (unshare -n), unsets every variable that could point a vendor elsewhere, gives the run its
# own domain id and scratch directory, and on exit stops every child it was told of (PIDS,
# SIGTERM then SIGKILL after ISOLATION_GRACE_S seconds, 0 = SIGKILL at once), shows the tails
# of the *.log files when the script failed, and removes the Fast DDS shared-memory files the
# run created (they stay behind after kill -9).
if [[ "${1:-}" != "--inside" ]]; then
  if [[ $(id -u) -eq 0 ]] && command -v ip >/dev/null && unshare -n true 2>/dev/null; then
    ISOLATED_NETNS=1 exec unshare -n -- bash "$0" --inside "$@"
  fi
  echo "note: not root, or no unshare/ip: running without a private network namespace"
  exec bash "$0" --inside "$@"
fi

PIDS=()
# CHECK_REPORT: the stack tests' one judgement of a digitus-launch report (check_report.py).
CHECK_REPORT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/check_report.py"
ISOLATION_GRACE_S=${ISOLATION_GRACE_S:-0}
# RT: the node flags that run a timed (wall-clock) node at SCHED_FIFO 20, as the shipped
# manifests run the control nodes (docs/realtime.md). The node applies them itself before its
# participant exists and says in one line when it is not permitted (not root).
RT=(--rt-policy fifo --rt-priority 20)

isolation_enter() {  # isolation_enter DOMAIN NAME
  [[ $(id -u) -eq 0 ]] && ip link set lo up 2>/dev/null
  unset ROS_DISCOVERY_SERVER CYCLONEDDS_URI FASTRTPS_DEFAULT_PROFILES_FILE DIGITUS_DDS \
    DIGITUS_DDS_PROFILE
  export SKIP_DEFAULT_XML_FILE=1 DIGITUS_DDS_DOMAIN=$1
  WORK=$(mktemp -d "/tmp/digitus-$2-test.XXXXXX")
  cd "$WORK" || exit 1
  SHM_BEFORE=$(ls /dev/shm 2>/dev/null | sort)
  trap isolation_cleanup EXIT
}

isolation_cleanup() {
  local rc=$?
  set +e
  declare -F isolation_on_exit >/dev/null && isolation_on_exit
  if [[ $ISOLATION_GRACE_S != 0 ]]; then
    for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
    sleep "$ISOLATION_GRACE_S"
  fi
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null; done
  # Loopback datagrams that a full socket receive buffer dropped in this test's own network
  # namespace (a reliable stream then waits for a repair, a discovery message for the next
  # announcement): shown when there were any, and on failure.
  if [[ -n ${ISOLATED_NETNS:-} && -r /proc/net/snmp ]]; then
    read -r udp_in udp_drop < <(awk '/^Udp:/ && n++ == 1 {print $2, $6}' /proc/net/snmp)
    [[ $rc -ne 0 || ${udp_drop:-0} -gt 0 ]] &&
      echo "udp in this test's network namespace: ${udp_in:-?} datagrams received, ${udp_drop:-?} dropped (receive buffer full)"
  fi
  if [[ $rc -ne 0 ]]; then
    for f in *.log; do [[ -f $f ]] && { echo "----- $f (tail)"; tail -n 20 "$f"; }; done
    [[ -n "${DIGITUS_KEEP_FAILED:-}" ]] && cp -r "$WORK" "$DIGITUS_KEEP_FAILED" &&
      echo "kept in $DIGITUS_KEEP_FAILED"
  fi
  comm -13 <(echo "$SHM_BEFORE") <(ls /dev/shm 2>/dev/null | sort) |
    grep -E '^(sem\.)?(fastrtps_|fast_datasharing_)' | while read -r f; do rm -f "/dev/shm/$f"; done
  rm -rf "$WORK"
  exit $rc
}

start() {  # start LOGNAME cmd... : in the background, remembered in PIDS (and LAST)
  local log=$1; shift
  "$@" >"$log" 2>&1 &
  PIDS+=($!)
  LAST=$!
}

wait_for_line() {  # wait_for_line FILE PATTERN SECONDS
  local deadline=$((SECONDS + $3))
  while ((SECONDS < deadline)); do
    grep -q "$2" "$1" 2>/dev/null && return 0
    sleep 0.05
  done
  echo "FAIL: timeout waiting for '$2' in $1:"; cat "$1" 2>/dev/null; return 1
}
