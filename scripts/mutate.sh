#!/usr/bin/env bash
# Mutation testing of the physics and control code, a measure of the test suite (not part of the
# test command; docs/testing.md). Draws N mutants at random with seed S over the named folders
# (default: coupling human_model control core learning), applies each to a copy of the tree in
# build-mutate/, rebuilds only that folder's test binaries, runs them, and prints
#   mutants=N killed=K
# then each folder's score and one line per survivor (file:line, the mutation). Results are kept
# in build-mutate/results_seed<S>.jsonl, so an interrupted run resumes where it stopped.
#   bash scripts/mutate.sh [--sample N] [--seed S] [--list] [--rerun-survivors] [FOLDER...]
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 scripts/mutate.py "$@"
