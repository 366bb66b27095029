#!/usr/bin/env bash
# The Python package (crates/aniso-py, docs/python.md): builds and installs it with pip from
# PyPI's maturin and numpy into a venv under target/, and runs its pytest tests, which check it
# against the calculator (cargo xtask contact) and contact-ffi built with cargo's test profile.
# Called by .ci/run after `cargo test --workspace`, whose test-profile builds those reuse.
set -euo pipefail
cd "$(dirname "$0")/.."

venv=target/py-venv
if ! python3 -m venv "$venv"; then
  apt-get install -y python3-venv && python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet maturin "numpy>=1.22" pytest
# The extension in the release profile with the overrides .ci/run exports (no LTO, 16 codegen
# units): results are the same bits, only the build is quicker.
"$venv/bin/pip" install --quiet ./crates/aniso-py
"$venv/bin/python" -m pytest -q crates/aniso-py/tests
