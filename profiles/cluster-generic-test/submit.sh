#!/usr/bin/env bash
# Local "cluster" submit command for snakemake-executor-plugin-cluster-generic.
# Usage: submit.sh RULE THREADS MEM_MB RUNTIME_MIN JOBSCRIPT
# Logs the submission, starts the job script as a separate detached process limited to RUNTIME_MIN
# minutes (timeout) and THREADS threads (OMP/OpenBLAS), and prints the job id on stdout.
set -euo pipefail
rule=$1 threads=$2 mem_mb=$3 runtime=$4 jobscript=$5
state=.cluster-generic-test
mkdir -p "$state/status" "$state/out"
id="local-$(date +%s%N)-$$"
printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$id" "$rule" "$threads" "$mem_mb" "$runtime" "$jobscript" \
  >> "$state/submissions.tsv"
export OMP_NUM_THREADS="$threads" OPENBLAS_NUM_THREADS="$threads"
setsid bash -c '
  timeout "$1m" bash "$2" > "$3/out/$4.log" 2>&1
  echo $? > "$3/status/$4.tmp" && mv "$3/status/$4.tmp" "$3/status/$4"
' _ "$runtime" "$jobscript" "$state" "$id" < /dev/null > /dev/null 2>&1 &
echo "$!" > "$state/status/$id.pid"
echo "$id"
