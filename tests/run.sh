#!/usr/bin/env bash
# The test command (README): installs what the tests need on a fresh Debian machine,
# starts the services they use (PostgreSQL 15 on 127.0.0.1, single-node Slurm), and runs
# the whole suite against real processes and databases.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/local/setup.sh
# shellcheck source=tests/services.sh
source tests/services.sh
# Numerical tests are built optimised ([profile.test] opt-level = 3 in Cargo.toml). The
# end-to-end tests start the `popsynth` and `popsynth-worker` this same build puts next to
# the test binaries (e2e::bin_dir), so the tree is compiled once, not also with --release.
cargo test --workspace --all-targets --no-fail-fast "$@"
