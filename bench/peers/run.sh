#!/usr/bin/env bash
# Peer comparison for issue #8: CasADi (SX -> C, cvodes), SciPy solve_ivp, SymPy lambdify.
# Needs only python3 (>= 3.10, with venv) and gcc.  Creates bench/peers/.venv (git-ignored),
# installs the pinned packages from PyPI, then runs bench.py.
#   bench/peers/run.sh            full run, writes bench/peers/results.json and reference_rhs.json
#   bench/peers/run.sh --quick    smoke test, writes results.quick.json (not a measurement)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"
python="${PYTHON:-python3}"
command -v gcc >/dev/null || { echo "run.sh: gcc is required" >&2; exit 1; }
if [ ! -x .venv/bin/python ]; then
    "$python" -m venv .venv
fi
stamp=.venv/.requirements.installed
if ! cmp -s requirements.txt "$stamp"; then
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
    cp requirements.txt "$stamp"
fi
exec .venv/bin/python bench.py "$@"
