#!/usr/bin/env bash
# Back home after a session's device calls (tools/study_segment.sh, tools/device_segment.sh): each condition
# of CONDITIONS that a segment holds is joined up, saved into the study's state and restored for the reports.
#
#   tools/study_home.sh CONDITIONS STATE RESTORED SEGMENT…
#
# SEGMENTs: the session's segment dirs in the order they trained (e.g. runs/s5/seg1 runs/s5/seg2). Per
# condition, the first SEGMENT that holds it is the base and every later one that holds it is merged onto it
# (`warpevo-carry merge`; a subset call, CONDITIONS=… tools/device_segment.sh, holds only some); the base is
# saved into STATE/<name> (`warpevo-carry save`: its stub and a history table) and RESTORED/<name> is
# rewritten from that state (`warpevo-carry restore`), ready for warpevo-report. A condition no SEGMENT holds
# is left as it was. Every table saved is numbered SAVE, the study's save: by default the one after the
# highest table number in STATE, so a condition that sat out saves keeps its tables in step with the
# study's. Stops at the first error, with what it had done so far kept (run it again with the SAVE it
# printed: the conditions saved already are left as they are).
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: $0 CONDITIONS STATE RESTORED SEGMENT…" >&2; exit 2; }
conditions=$1 state=$2 restored=$3
shift 3
carry=(python3 -m warpevo.tools.carry)
last=0000
if [ -d "$state" ]; then
  last=$(find "$state" -path '*/history/*' -name '[0-9][0-9][0-9][0-9].csv.xz' -printf '%f\n' | sort | tail -n 1)
  last=${last:-0000}
fi
save=${SAVE:-$(printf '%04d' $((10#${last:0:4} + 1)))}
echo "save $save"
while read -r name _; do
  case "$name" in ''|'#'*) continue;; esac
  base=""
  for seg in "$@"; do
    [ -d "$seg/$name" ] || continue
    if [ -z "$base" ]; then base=$seg/$name; else "${carry[@]}" merge "$seg/$name" "$base"; fi
  done
  [ -n "$base" ] || { echo "$name: in no segment, left as it was"; continue; }
  "${carry[@]}" save "$base" "$state/$name" --table "$save"
  rm -rf "${restored:?}/$name"
  "${carry[@]}" restore "$state/$name" "$restored/$name"
done < "$conditions"
