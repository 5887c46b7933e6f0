#!/usr/bin/env bash
# The long runs behind the documents, resumable across machines.
#
# Usage: tools/campaign.sh RESULTS [STEP...]      (from the project root, with the package installed)
#        tools/campaign.sh --list
#
# Each step runs (or finishes) one campaign into RESULTS/<step>. Before it runs, the
# summaries kept in docs/runs/<step> (python -m teaming.summaries) are restored into
# RESULTS/<step>, so that the studies finished on another machine are not run again;
# after it, and every KEEP_EVERY_S seconds while it runs, the complete studies'
# summaries are kept back into docs/runs/<step> (commit them). With no STEP, every step
# in order. Per-tick logs stay in RESULTS. Exit status: 0 done, 1 a step failed, 2 a
# mistake in the arguments.
set -u -o pipefail
project=$(cd "$(dirname "$0")/.." && pwd)
PY=${PYTHON:-python}
KEEP_EVERY_S=${KEEP_EVERY_S:-600}

declare -A COMMAND=(
  [paper-x100]="-m teaming.run gift_wrap --replicates 100 --resume --out"
  [four-x20]="-m teaming.run gift_wrap --conditions fixed,plan,policy,policy_fast --replicates 20 --resume --out"
  [calibration-history]="tools/calibration_history.py --replicates 5 --settings free_heading,centre_clearance --out"
  [pop-careful-x10]="-m teaming.run gift_wrap_careful --replicates 10 --resume --out"
  [pop-uninstructed-x10]="-m teaming.run gift_wrap_uninstructed --replicates 10 --resume --out"
  [pop-distracted-x10]="-m teaming.run gift_wrap_distracted --replicates 10 --resume --out"
  [pop-practised-x10]="-m teaming.run gift_wrap_practised --replicates 10 --resume --out"
  [sensitivity-gift]="-m analysis.sensitivity --participants 12 --trajectories 4 --top 4 --sobol-samples 8 --out"
  [teleop-grasping-x50]="-m teaming.run teleop_grasping --replicates 50 --resume --out"
  [teleop-feeding-x50]="-m teaming.run teleop_feeding --replicates 50 --resume --out"
  [operator-screen-grasping]="-m analysis.sensitivity teleop_grasping --participants 4 --trajectories 4 --no-sobol --out"
  [operator-screen-feeding]="-m analysis.sensitivity teleop_feeding --participants 4 --trajectories 4 --no-sobol --out"
  [safety]="tools/safety_study.py --out"
)
ORDER=(paper-x100 calibration-history four-x20 pop-careful-x10 pop-uninstructed-x10 pop-distracted-x10 pop-practised-x10
       sensitivity-gift teleop-grasping-x50 teleop-feeding-x50 operator-screen-grasping operator-screen-feeding
       safety)

if [ "${1:-}" = "--list" ]; then
  for step in "${ORDER[@]}"; do echo "$step: python ${COMMAND[$step]} RESULTS/$step"; done
  exit 0
fi
if [ $# -lt 1 ] || [ -z "$1" ] || [ "${1:0:1}" = "-" ]; then
  echo "campaign.sh: error: expected RESULTS [STEP...] or --list (see the header of tools/campaign.sh)" >&2
  exit 2
fi
case $KEEP_EVERY_S in
  ''|*[!0-9]*|0) echo "campaign.sh: error: KEEP_EVERY_S=$KEEP_EVERY_S; expected a whole number of seconds >= 1" >&2; exit 2 ;;
esac
results=$(realpath -m "$1"); shift  # before the cd: a relative RESULTS is the caller's
steps=("$@"); [ ${#steps[@]} -eq 0 ] && steps=("${ORDER[@]}")
for step in "${steps[@]}"; do
  if [ -z "$step" ] || [ -z "${COMMAND[$step]+x}" ]; then
    echo "campaign.sh: error: '$step' is not a step; expected one of ${ORDER[*]}" >&2; exit 2
  fi
done
cd "$project"

run=""
stop() {  # Ctrl-C or SIGTERM: the study saves what finished (it turns SIGTERM into an interruption)
  [ -n "$run" ] && kill -TERM "$run" 2>/dev/null && wait "$run"
  [ -n "${step:-}" ] && keep "$step"
  exit 130
}
trap stop INT TERM

keep() {  # the complete studies' summaries of RESULTS/<step> into docs/runs/<step>; says so if it fails
  [ -d "$results/$1" ] || return 0
  [ -n "$(find "$results/$1" -name manifest.json -print -quit)" ] || return 0
  $PY -m teaming.summaries "$results/$1" "docs/runs/$1" 2>&1 | grep -v "^left out" | sed "s|^|$1: |" \
    || echo "$1: keeping the summaries failed (see above)" >&2
}

status=0
for step in "${steps[@]}"; do
  if [ -d "docs/runs/$step" ]; then
    $PY -m teaming.summaries "docs/runs/$step" "$results/$step" 2>&1 | sed "s|^|$step: restored: |" \
      || { echo "$step: restoring docs/runs/$step failed; not running it" >&2; status=1; continue; }
  fi
  echo "$step: $(date -u +%FT%TZ) python ${COMMAND[$step]} $results/$step"
  # shellcheck disable=SC2086
  $PY ${COMMAND[$step]} "$results/$step" &
  run=$!
  while kill -0 "$run" 2>/dev/null; do
    for _ in $(seq "$KEEP_EVERY_S"); do kill -0 "$run" 2>/dev/null || break; sleep 1; done
    keep "$step"
  done
  wait "$run"; rc=$?
  run=""
  keep "$step"
  echo "$step: $(date -u +%FT%TZ) exit $rc"
  [ $rc -eq 0 ] || status=1
done
exit $status
