#!/usr/bin/env bash
# One chunk of an inkgraph frame job per Slurm array task.
#
#   sbatch --array=1-4 contrib/slurm/inkgraph-array.sh FRAMES CHUNK OUT JOBDIR [RENDER OPTIONS...]
#
# FRAMES is the job's length (frames 1-FRAMES), CHUNK the frames a task renders: task T
# renders frames (T-1)*CHUNK+1 to T*CHUNK, so --array=1-ceil(FRAMES/CHUNK). OUT is the
# output template (renders/f_####.png), JOBDIR the folder each task's manifest goes to
# (manifest_T.json; `inkgraph manifest merge` joins them). The options after JOBDIR go
# to `inkgraph render` as they are (the graph, --model, --size, --turn ...).
#
# Requeue-safe: a task that is requeued, preempted or killed and run again keeps every
# frame already written (--no-overwrite: a frame whose file is a whole PNG) and renders
# the rest; frames are written atomically, so a kill leaves no partial file.
# `inkgraph farm slurm` writes this script beside the job and submits it; INKGRAPH names
# the binary (default: inkgraph on PATH).
#SBATCH --job-name=inkgraph
#SBATCH --requeue
#SBATCH --ntasks=1
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=1-N $0 FRAMES CHUNK OUT JOBDIR [RENDER OPTIONS...]" >&2
    exit 2
fi
frames=$1 chunk=$2 out=$3 job=$4
shift 4
task=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}
first=$(( (task - 1) * chunk + 1 ))
last=$(( task * chunk < frames ? task * chunk : frames ))
if [ "$first" -gt "$frames" ]; then
    echo "task $task: frames $first-$last lie past the job's $frames frames; nothing to do"
    exit 0
fi
# The job's length is every chunk's turntable length, so a chunk turns as the job does.
exec "${INKGRAPH:-inkgraph}" render "$@" --frames "$first-$last" --turn-frames "$frames" \
    -o "$out" --no-overwrite --manifest "$job/manifest_$task.json"
