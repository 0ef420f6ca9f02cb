#!/usr/bin/env bash
# run_commission.sh DOMAIN TEST_EXE "TEST NAME" — runs one test case of test_commission_stack
# inside the DDS isolation frame (private network namespace when root, its own domain id in
# DIGITUS_DDS_DOMAIN, a scratch working directory, cleanup on exit). The test case starts
# digitus-commission (which starts plant and gateway) and the seed-ramp nodes itself and
# stops them by pid.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 EXE=$2 NAME=$3
isolation_enter "$DOMAIN" commission
# -w NoTests: a name that matches no test case fails (a comma in it would split it).
"$EXE" -w NoTests "$NAME"
