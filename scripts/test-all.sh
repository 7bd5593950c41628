#!/usr/bin/env bash
# Runs every test of the project from a fresh clone: formatting, lints, docs,
# the Rust tests, the CLI end-to-end tests, the Python package's tests and its
# type stub check. Installs what the tests need first (pip).
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
echo "== installing test requirements"
"$PY" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

echo "== cargo fmt"
cargo fmt --all -- --check

echo "== cargo clippy"
cargo clippy --release --workspace --all-targets -- -D warnings

echo "== cargo doc"
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --workspace -q

echo "== cargo test (tether-core, tether-app, tether-cli)"
cargo test --release

echo "== building the tether binary and the Python package"
cargo build --release -p tether-cli
"$PY" -m pip install --quiet --disable-pip-version-check ./crates/tether-py

echo "== pytest"
TETHER_BIN="$PWD/target/release/tether" "$PY" -m pytest -q tests/python

echo "== stubtest"
allow=()
[ -f crates/tether-py/stubtest-allowlist.txt ] && allow=(--allowlist crates/tether-py/stubtest-allowlist.txt)
"$PY" -m mypy.stubtest tether "${allow[@]}"
echo "== all tests passed"
