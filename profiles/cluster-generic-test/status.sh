#!/usr/bin/env bash
# Status command for the local cluster: prints running, success or failed for a job id of submit.sh.
set -euo pipefail
state=.cluster-generic-test/status
id=$1
if [ -f "$state/$id" ]; then
  if [ "$(cat "$state/$id")" = "0" ]; then echo success; else echo failed; fi
elif [ -f "$state/$id.pid" ] && kill -0 "$(cat "$state/$id.pid")" 2>/dev/null; then
  echo running
elif [ -f "$state/$id.pid" ]; then
  sleep 1  # the exit status is written just before the process ends
  if [ -f "$state/$id" ] && [ "$(cat "$state/$id")" = "0" ]; then echo success; else echo failed; fi
else
  echo failed
fi
