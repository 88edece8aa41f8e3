#!/bin/sh
# Run an interFoam case written by make_case.py: fv/run.sh OUTDIR [--end-time T] [--np N]
# blockMesh (then topoSet and subsetMesh for a staircase mesh), setFields, interFoam, with Debian's
# OpenFOAM (v1912: its bashrc is broken, the binaries run with WM_PROJECT_DIR exported). With --np N
# (N > 1) interFoam runs on N MPI ranks (decomposePar, mpirun -np N interFoam -parallel,
# reconstructPar). Logs go to OUTDIR/log.<tool>; OUTDIR/run_info.json records the wall time of each
# step and of interFoam, its CPU time (rank 0 times the ranks), the cell count, the number of time steps and
# cell updates per second. Exit status: that of the first tool that fails (its log's tail is printed).
set -u
wall=0
dir=${1:?usage: run.sh OUTDIR [--end-time T] [--np N]}
shift
end=""
np=1
while [ $# -gt 0 ]; do
  case "$1" in
    --end-time) end=${2:?--end-time needs a value}; shift 2 ;;
    --np) np=${2:?--np needs a value}; shift 2 ;;
    *) echo "run.sh: unknown option $1 (accepted: --end-time T, --np N)" >&2; exit 2 ;;
  esac
done
[ -f "$dir/Allrun" ] || { echo "run.sh: $dir/Allrun missing (write the case with fv/make_case.py)" >&2; exit 2; }
command -v interFoam >/dev/null || { echo "run.sh: interFoam not found (apt-get install openfoam)" >&2; exit 2; }
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export OMP_NUM_THREADS=1
cd "$dir" || exit 2
if [ -n "$end" ]; then foamDictionary -entry endTime -set "$end" system/controlDict >/dev/null || exit 2; fi
now() { date +%s.%N; }
timings=""
run_step() {  # tool command...
  tool=$1
  shift
  t0=$(now)
  "$@" > "log.$tool" 2>&1
  rc=$?
  t1=$(now)
  dt=$(awk "BEGIN {print $t1 - $t0}")
  timings="$timings \"$tool\": $dt,"
  [ "$tool" = interFoam ] && wall=$dt
  if [ $rc -ne 0 ]; then
    echo "run.sh: $* failed (exit $rc); the end of $dir/log.$tool:" >&2
    tail -n 20 "log.$tool" >&2
    exit $rc
  fi
}
while IFS= read -r line; do
  case "$line" in ''|'#'*|cd\ *) continue ;; esac
  tool=${line%% *}
  if [ "$tool" = cp ]; then sh -c "$line" || exit 2; continue; fi
  if [ "$tool" = interFoam ] && [ "$np" -gt 1 ]; then
    foamDictionary -entry numberOfSubdomains -set "$np" system/decomposeParDict >/dev/null || exit 2
    foamDictionary -entry simpleCoeffs/n -set "($np 1 1)" system/decomposeParDict >/dev/null || exit 2
    rm -rf processor*
    run_step decomposePar decomposePar
    mpi_root=""
    [ "$(id -u)" = 0 ] && mpi_root="--allow-run-as-root"
    run_step interFoam mpirun $mpi_root -np "$np" interFoam -parallel
    run_step reconstructPar reconstructPar
    continue
  fi
  # shellcheck disable=SC2086
  run_step "$tool" $line
done < Allrun
cells=$(checkMesh -constant -noTopology 2>/dev/null | awk '/^ *cells:/ {print $2; exit}')
steps=$(grep -c '^Time = ' log.interFoam)
cpu=$(awk -v np="$np" '/ExecutionTime/ {w=$3} END {print w * np}' log.interFoam)  # rank 0 times the ranks
last=$(awk '/^Time = / {t=$3} END {print t+0}' log.interFoam)
ups=$(awk "BEGIN {print ($wall > 0) ? $cells * $steps / $wall : 0}")
cat > run_info.json <<JSON
{"solver": "interFoam", "openfoam": "v1912 (Debian package)",
 "cells": $cells, "time_steps": $steps, "end_time_s": $last, "wall_s": $wall, "cpu_s": $cpu,
 "cell_updates_per_s": $ups, "threads": $np, "ranks": $np, "step_wall_s": {${timings%,} }}
JSON
echo "run.sh: $dir: $cells cells, $steps time steps to t = $last s in $wall s on $np rank(s) ($ups cell updates/s)"
