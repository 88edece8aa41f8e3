#!/bin/sh
# Run an interFoam case written by make_case.py: fv/run.sh OUTDIR [--end-time T]
# blockMesh (then topoSet and subsetMesh for a staircase mesh), setFields, interFoam, with Debian's
# OpenFOAM (v1912: its bashrc is broken, the binaries run with WM_PROJECT_DIR exported). Logs go to
# OUTDIR/log.<tool>; OUTDIR/run_info.json records the wall time of each step and of interFoam, the
# cell count, the number of time steps and cell updates per second. Exit status: that of the first
# tool that fails (its log's tail is printed).
set -u
wall=0
dir=${1:?usage: run.sh OUTDIR [--end-time T]}
shift
end=""
if [ "${1:-}" = "--end-time" ]; then end=${2:?--end-time needs a value}; fi
[ -f "$dir/Allrun" ] || { echo "run.sh: $dir/Allrun missing (write the case with fv/make_case.py)" >&2; exit 2; }
command -v interFoam >/dev/null || { echo "run.sh: interFoam not found (apt-get install openfoam)" >&2; exit 2; }
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export OMP_NUM_THREADS=1
cd "$dir" || exit 2
if [ -n "$end" ]; then foamDictionary -entry endTime -set "$end" system/controlDict >/dev/null || exit 2; fi
now() { date +%s.%N; }
timings=""
while IFS= read -r line; do
  case "$line" in ''|'#'*|cd\ *) continue ;; esac
  tool=${line%% *}
  t0=$(now)
  if [ "$tool" = cp ]; then sh -c "$line" || exit 2; continue; fi
  sh -c "$line" > "log.$tool" 2>&1
  rc=$?
  t1=$(now)
  dt=$(awk "BEGIN {print $t1 - $t0}")
  timings="$timings \"$tool\": $dt,"
  [ "$tool" = interFoam ] && wall=$dt
  if [ $rc -ne 0 ]; then
    echo "run.sh: $line failed (exit $rc); the end of $dir/log.$tool:" >&2
    tail -n 20 "log.$tool" >&2
    exit $rc
  fi
done < Allrun
cells=$(checkMesh -constant -noTopology 2>/dev/null | awk '/^ *cells:/ {print $2; exit}')
steps=$(grep -c '^Time = ' log.interFoam)
cpu=$(awk '/ExecutionTime/ {w=$3} END {print w+0}' log.interFoam)
last=$(awk '/^Time = / {t=$3} END {print t+0}' log.interFoam)
ups=$(awk "BEGIN {print ($wall > 0) ? $cells * $steps / $wall : 0}")
cat > run_info.json <<JSON
{"solver": "interFoam", "openfoam": "v1912 (Debian package)",
 "cells": $cells, "time_steps": $steps, "end_time_s": $last, "wall_s": $wall, "cpu_s": $cpu,
 "cell_updates_per_s": $ups, "threads": 1, "step_wall_s": {${timings%,} }}
JSON
echo "run.sh: $dir: $cells cells, $steps time steps to t = $last s in $wall s ($ups cell updates/s)"
