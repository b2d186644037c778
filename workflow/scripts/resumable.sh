#!/usr/bin/env bash
# Usage: resumable.sh OUT_DIR ATTEMPT_DIGEST COMMAND [ARGS...]
#
# Runs a checkpointing softcoevo command (coevolve, afpo) so that Snakemake's reruns mean what they
# say. The command resumes from OUT_DIR/checkpoint.json whenever one exists; that is wanted only when
# Snakemake restarts a job that was interrupted (killed, timed out, node lost). When Snakemake reruns
# a job for any other reason -- forced with -R, changed settings (params), newer inputs -- the old
# checkpoint must not be resumed (a finished one would just rewrite the old results, a mismatching
# one is refused by the command). A marker file holding the digest of the job's settings and input
# contents exists exactly while an attempt is in progress:
#   marker present with the same digest -> the previous attempt of this job was interrupted: resume;
#   otherwise                           -> remove the checkpoint and start afresh.
set -euo pipefail
out=$1
digest=$2
shift 2
marker="$out/.snakemake-attempt"
mkdir -p "$out"
if [ -f "$marker" ] && [ "$(cat "$marker")" = "$digest" ]; then
  echo "resumable.sh: resuming the interrupted attempt in $out" >&2
elif [ -f "$out/checkpoint.json" ]; then
  echo "resumable.sh: not an interrupted attempt of this job: removing $out/checkpoint.json" >&2
  rm -f "$out/checkpoint.json"
fi
printf '%s\n' "$digest" > "$marker.tmp"
mv -f "$marker.tmp" "$marker"
"$@"
rm -f "$marker"
