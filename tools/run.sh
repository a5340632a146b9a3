#!/usr/bin/env bash
# Run one command in the panto_ros environment (see tools/env.sh), e.g.
#   tools/run.sh panto --help
#   tools/run.sh python -m pytest test/
set -eo pipefail
if [[ $# -eq 0 ]]; then
  echo "usage: tools/run.sh COMMAND [ARGS...]" >&2
  exit 2
fi
# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
set -u
exec "$@"
