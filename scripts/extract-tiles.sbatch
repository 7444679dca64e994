#!/bin/bash
# The tiles of scripts/extract-tiles as a Slurm array job, for HPC sites without Dask.
#
#   scripts/extract-tiles --zoom 14 --out-dir /scratch/de --list-tiles -- \
#       --roads /shared/de/roads.gpkg --buildings /shared/de/buildings.gpkg
#   n=$(wc -l < /scratch/de/tiles.txt)                 # e.g. 31,000 tiles at zoom 14
#   per=32                                             # tiles per array task
#   jid=$(sbatch --parsable --array=0-$(( (n + per - 1) / per - 1 ))%200 \
#           --export=ALL,UT_TILES_PER_TASK=$per scripts/extract-tiles.sbatch /scratch/de)
#   sbatch --dependency=afterok:$jid --wrap \
#       "scripts/extract-tiles --zoom 14 --out-dir /scratch/de -o /scratch/de.gpkg -- <same inputs>"
#
# The last command finds every tile done (their maps exist), runs none and merges them; if
# some array task failed, it runs the missing tiles itself (or resubmit the array: tasks
# skip tiles already written). Each tile is written atomically by utrench-extract, so a
# task killed at its time limit leaves no half map, only tiles to redo.
#
# The argument is the out-dir of `extract-tiles --list-tiles` (tiles.txt: one Z/X/Y a line;
# extract-args.json: the utrench-extract arguments every tile gets, with the default height
# and metric CRS of the survey). utrench-extract is taken from PATH or UT_BIN_DIR.
#SBATCH --job-name=utrench-tiles
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=utrench-tiles-%A_%a.log
set -euo pipefail

out_dir=${1:?usage: sbatch --array=0-N scripts/extract-tiles.sbatch OUT_DIR}
per=${UT_TILES_PER_TASK:-1}
task=${SLURM_ARRAY_TASK_ID:?not an array task (sbatch --array=...)}
extract=${UT_BIN_DIR:+$UT_BIN_DIR/}utrench-extract
mapfile -t args < <(/usr/bin/python3 -c 'import json,sys; print("\n".join(json.load(open(sys.argv[1]))))' \
                    "$out_dir/extract-args.json")
mkdir -p "$out_dir/tiles"
first=$(( task * per + 1 ))
last=$(( first + per - 1 ))
status=0
while read -r tile; do
  out="$out_dir/tiles/${tile//\//-}.gpkg"
  if [ -e "$out" ]; then
    echo "tile $tile: already done"
    continue
  fi
  if /usr/bin/time -f "tile $tile: %e s, %M KB peak" "$extract" "${args[@]}" --tile "$tile" -q -o "$out"; then
    :
  else
    echo "tile $tile: FAILED (exit $?)" >&2
    status=1
  fi
done < <(sed -n "${first},${last}p" "$out_dir/tiles.txt")
exit $status
