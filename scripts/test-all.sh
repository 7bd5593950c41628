#!/usr/bin/env bash
# Runs every test of the project from a fresh clone: formatting, lints, docs,
# the Rust tests (the #[ignore]d heavy ones included), the CLI end-to-end
# tests, the Python package's tests and its type stub check.
#
# Python: when PYTHON is set, that interpreter is used as it is (it must be
# able to `pip install`: a virtual environment or a conda environment). Else,
# inside an activated virtual environment, its python3 is used; otherwise the
# script creates (once, with $BASE_PYTHON, default python3) and uses a
# project environment `.venv` at the repository root (git-ignored), so that
# it works where the system Python is "externally managed" (PEP 668: Debian
# 12, Ubuntu >= 23.04). The test requirements and the package are installed
# into that environment, never into the system Python.
#
# Parts alone: `bash scripts/test-all.sh --rust` (fmt, clippy, doc, cargo
# test) or `bash scripts/test-all.sh --python` (build, install, pytest,
# stubtest).
set -euo pipefail
cd "$(dirname "$0")/.."

part=all
case "${1:-}" in
"") ;;
--rust) part=rust ;;
--python) part=python ;;
-h | --help)
    awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"
    exit 0
    ;;
*)
    echo "usage: bash scripts/test-all.sh [--rust|--python]" >&2
    exit 2
    ;;
esac

target_dir=${CARGO_TARGET_DIR:-$PWD/target}

# The Python interpreter to test with (see the header).
python_env() {
    if [ -n "${PYTHON:-}" ]; then
        PY=$PYTHON
        return
    fi
    local base=${BASE_PYTHON:-python3}
    if ! command -v "$base" >/dev/null 2>&1; then
        echo "error: $base not found: the Python tests need Python >= 3.9 (Debian/Ubuntu: sudo apt install python3 python3-venv)" >&2
        exit 1
    fi
    if "$base" -c 'import sys; sys.exit(0 if sys.prefix != sys.base_prefix else 1)'; then
        # Already inside a virtual environment.
        PY=$base
        return
    fi
    if [ ! -x .venv/bin/python ]; then
        if ! "$base" -c 'import venv, ensurepip' >/dev/null 2>&1; then
            echo "error: cannot create the project environment .venv: $base has no venv/ensurepip module." >&2
            echo "       Debian/Ubuntu: sudo apt install python3-venv   (or set PYTHON to an interpreter that can pip install)" >&2
            exit 1
        fi
        echo "== creating the project environment .venv ($("$base" --version 2>&1))"
        if ! "$base" -m venv .venv; then
            rm -rf .venv
            echo "error: '$base -m venv .venv' failed (Debian/Ubuntu: sudo apt install python3-venv)" >&2
            exit 1
        fi
    fi
    PY=$PWD/.venv/bin/python
}

rust_tests() {
    echo "== cargo fmt"
    cargo fmt --all -- --check

    echo "== cargo clippy"
    cargo clippy --release --workspace --all-targets -- -D warnings

    echo "== cargo doc"
    RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --workspace -q

    echo "== cargo test (tether-core, tether-app, tether-cli; heavy tests included)"
    cargo test --release -- --include-ignored
}

python_tests() {
    python_env
    echo "== installing test requirements into $("$PY" -c 'import sys; print(sys.prefix)')"
    "$PY" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

    echo "== building the tether binary and the Python package"
    cargo build --release -p tether-cli
    "$PY" -m pip install --quiet --disable-pip-version-check ./crates/tether-py

    echo "== pytest"
    TETHER_BIN="$target_dir/release/tether" "$PY" -m pytest -q tests/python

    echo "== stubtest"
    allow=()
    [ -f crates/tether-py/stubtest-allowlist.txt ] && allow=(--allowlist crates/tether-py/stubtest-allowlist.txt)
    "$PY" -m mypy.stubtest tether "${allow[@]}"
}

case $part in
all)
    # The Python environment first: a missing python3-venv fails in seconds.
    python_env
    rust_tests
    python_tests
    ;;
rust) rust_tests ;;
python) python_tests ;;
esac
echo "== all tests passed"
