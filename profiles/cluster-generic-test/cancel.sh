#!/usr/bin/env bash
# Cancel command for the local cluster: stops the process groups of the given job ids.
state=.cluster-generic-test/status
for id in "$@"; do
  if [ -f "$state/$id.pid" ]; then kill -- "-$(cat "$state/$id.pid")" 2>/dev/null || true; fi
done
