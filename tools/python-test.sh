#!/usr/bin/env bash
# The Python package from a fresh clone: a virtual environment under target/py-venv, the pinned
# build and test requirements, `pip install ./python` (maturin builds crates/python), the
# pytest suite (python/tests) and the quick-start notebook executed with nbclient.
#
#   bash tools/python-test.sh
#
# Needs python3 (>= 3.9) with venv and PyPI; installs nothing outside target/. The agreement
# tests run the command line: target/debug/hunting is built first (already there after
# `cargo test --workspace`). HUNTING_PY_PROFILE picks the cargo profile of the extension:
# default `dev` (opt-level 2, the profile of `cargo test`, whose compiled dependencies it
# reuses, so that after the Rust tests only pyo3, numpy and the extension are compiled);
# `release` is what a plain `pip install ./python` builds.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
VENV="$ROOT/target/py-venv"
PY=${PYTHON:-python3}
# The build backend (maturin, from the pinned requirements) runs from the venv.
export PATH="$VENV/bin:$PATH"

echo "== python: venv $VENV"
if [ ! -x "$VENV/bin/python" ]; then
    "$PY" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q -r python/requirements-test.txt

# After `cargo test --workspace` (the README's test command, which .ci/run runs first) the
# binary is there and current; building it again with `-p` could unify features differently
# and recompile the CLI crate for minutes.
if [ ! -x target/debug/hunting ]; then
    echo "== python: cargo build -p hunting-cli (for the agreement tests)"
    cargo build -q -p hunting-cli
fi

echo "== python: pip install ./python"
start=$(date +%s)
# No build isolation: maturin comes from the pinned requirements, nothing else is fetched.
export MATURIN_PEP517_ARGS="--profile ${HUNTING_PY_PROFILE:-dev}"
"$VENV/bin/python" -m pip install -q --no-build-isolation --force-reinstall --no-deps ./python
echo "   built and installed in $(( $(date +%s) - start )) s"
"$VENV/bin/python" -c "import hunting; print(hunting.hopf())"

echo "== python: pytest"
# From the root: the source folder python/hunting must not shadow the installed package.
HUNTING_CLI="$ROOT/target/debug/hunting" "$VENV/bin/python" -m pytest -q -p no:cacheprovider python/tests

echo "== python: examples/quickstart.ipynb"
"$VENV/bin/python" - <<'PY'
import time
import nbformat
from nbclient import NotebookClient

nb = nbformat.read("examples/quickstart.ipynb", as_version=4)
t0 = time.monotonic()
NotebookClient(nb, timeout=600, kernel_name="python3",
               resources={"metadata": {"path": "examples"}}).execute()
print(f"   executed {sum(c.cell_type == 'code' for c in nb.cells)} code cells "
      f"in {time.monotonic() - t0:.1f} s")
PY
