#!/usr/bin/env bash
#SBATCH --job-name=vkshade-turntable
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#
# One vkshade job, a turntable of the bunny, rendered by the tasks of a job array
# (docs/jobs.md, "On a cluster"):
#
#   jobid=$(sbatch --parsable --array=0-7 examples/slurm/render-array.sbatch)
#   sbatch --dependency=afterok:$jobid --kill-on-invalid-dep=yes examples/slurm/render-array.sbatch \
#       --resume --sheet out/sheet.png --animation out/turntable.png
#
# Task i renders frames k with k mod 8 = i: vkshade reads its shard from SLURM_ARRAY_TASK_ID,
# SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT and writes out/manifest.shard-i-of-8.jsonl.
# The array must be dense (0-7 or 1-8, not 0-14:2). The second job is no array: it runs the
# whole job with --resume, skips the frames the shards' manifests record, and makes the
# contact sheet and the animation from the shards' files (--kill-on-invalid-dep=yes: if a task
# fails, it is cancelled rather than left pending). Slurm's default log files are
# slurm-JOB_TASK.out for the array's tasks and slurm-JOB.out for the second job.
#
# One task again (its node died, say): `sbatch ... render-array.sbatch --shard 3/8 --resume`.
# Not `--array=3`: an array of one task is a whole job to vkshade (shard 0 of 1).
#
# Arguments after the script's name go to vkshade. Set at submission (sbatch passes the
# environment on): VKSHADE, the binary (default: vkshade on PATH); OUT, the folder (out);
# VIEWS and SIZE, the turntable (120 views of 640x480).
set -euo pipefail
out=${OUT:-out}
"${VKSHADE:-vkshade}" render tests/data/meshes/stanford-bunny.obj \
    --orbit "${VIEWS:-120}" --size "${SIZE:-640x480}" -o "$out/{view:03}.png" \
    --manifest "$out/manifest.jsonl" --transforms "$out/transforms.json" "$@"
