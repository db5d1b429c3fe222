#!/bin/bash
# One shard of a class, as a task of a Slurm array job: task I grades every 4th folder of class/
# from the I-th (sorted by name) into grades-I.csv. Submit it from the folder that holds class/
# and roster.csv, one task per shard (for N shards: --array=0-(N-1) and /N below):
#     sbatch --wait --array=0-3 -o grade-%a.log grade.sh
# A shard that failed is submitted again alone (sbatch --array=I ...): --resume keeps the students
# it had graded. Then join the shards:
#     course-kin grade-merge grades-*.csv --out grades.csv --gradebook book.csv
#SBATCH --job-name=grade
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${COURSE_KIN:=course-kin}"
$COURSE_KIN grade class/* --roster roster.csv --shard "$SLURM_ARRAY_TASK_ID/4" --resume \
    --out "grades-$SLURM_ARRAY_TASK_ID.csv"
