#!/bin/sh
# Every run and report behind docs/fv-comparison.md, docs/speed-vs-error.md and docs/figures.md:
#   postprocess/reproduce_comparison.sh WORK_DIR [JOBS]
# Runs lbm_drum on the reference cases (quick resolution, one thread each) into WORK_DIR/lbm/, the
# interFoam variants (fv/make_case.py + fv/run.sh, Debian's OpenFOAM, one core each) into
# WORK_DIR/fv/, then compare.py, speed_vs_error.py and figures.py into WORK_DIR/reports/.
# JOBS runs side by side (default 2: this machine's cores). About 3 hours on 2 cores, most of it
# interFoam. Runs already complete (summary.json or run_info.json present) are kept.
set -eu
work=${1:?usage: reproduce_comparison.sh WORK_DIR [JOBS]}
jobs=${2:-2}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
exe=${LBM_DRUM:-$root/build/apps/lbm_drum}
py=/usr/bin/python3
mkdir -p "$work/lbm" "$work/fv" "$work/reports"
list="$work/jobs.txt"
: > "$list"
for c in fill30_omega0.3 fill30_omega4.05 fill30_omega8.81 fill30_omega37.06 fill25_omega0.3 fill50_omega0.3 \
         fill50_omega4.05 fill25_omega0.3_LD0.05 fill25_omega0.3_LD0.2; do
  [ -f "$work/lbm/$c/summary.json" ] || echo "OMP_NUM_THREADS=1 $exe $root/cases/reference/$c.toml --out $work/lbm/$c --overwrite --threads 1 --quiet" >> "$list"
done
fv() {  # name case variant [make_case options]
  name=$1; case=$2; variant=$3; shift 3
  [ -f "$work/fv/$name/run_info.json" ] && return 0
  echo "$py $here/fv/make_case.py $root/cases/reference/$case.toml $work/fv/$name --variant $variant --overwrite $* > /dev/null && sh $here/fv/run.sh $work/fv/$name" >> "$list"
}
fv roll_mu_i_const_p fill30_omega0.3 mu_i_const_p
fv roll_newtonian fill30_omega0.3 newtonian
fv casc_mu_i_const_p fill30_omega4.05 mu_i_const_p
fv casc_newtonian fill30_omega4.05 newtonian
fv roll_mu_i_const_p_32 fill30_omega0.3 mu_i_const_p --cells-across 32
fv roll_mu_i_const_p_48 fill30_omega0.3 mu_i_const_p --cells-across 48
echo "$py $here/speed_vs_error.py $root/cases/reference/fill30_omega0.3.toml --ladder 32,48,64,96,128,192 --float 64,128 --slab-cells 1 --out $work/reports/sve_roll_lbm > $work/reports/sve_roll_lbm.log" >> "$list"
echo "$py $here/speed_vs_error.py $root/cases/validation/incline.toml --exact bagnold --ladder 12,16,20,28,40 --float 20 --out $work/reports/sve_bagnold > $work/reports/sve_bagnold.log" >> "$list"
# xargs runs the list JOBS at a time (one core each).
tr '\n' '\0' < "$list" | xargs -0 -P "$jobs" -I{} sh -c '{}'
rep=$work/reports
$py "$here/compare.py" "$work/lbm/fill30_omega0.3" "$work/fv/roll_mu_i_const_p" "$work/fv/roll_newtonian" \
  --out "$rep/rolling" --title "fill 0.3, omega 0.3 rad/s (rolling): lbm_drum against interFoam"
$py "$here/compare.py" "$work/lbm/fill30_omega4.05" "$work/fv/casc_mu_i_const_p" "$work/fv/casc_newtonian" \
  --out "$rep/cascading" --title "fill 0.3, omega 4.05 rad/s (cascading): lbm_drum against interFoam"
$py "$here/speed_vs_error.py" "$root/cases/reference/fill30_omega0.3.toml" --ladder 32,48,64,96,128,192 --float 64,128 \
  --out "$rep/sve_roll_lbm" --fv "$work/fv/roll_mu_i_const_p_32" "$work/fv/roll_mu_i_const_p_48" "$work/fv/roll_mu_i_const_p" \
  --fv-reference "$work/fv/roll_mu_i_const_p" > "$rep/sve_roll.md"
$py "$here/figures.py" "$work/lbm" --out "$rep/figures"
echo "reproduce_comparison.sh: reports in $rep"
