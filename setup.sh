#!/usr/bin/env bash
# Sets up mp-gym in ./.venv on a fresh machine with Python 3.11 (idempotent, offline-friendly).
# torch is installed first and pinned: an unpinned torch would pull a multi-GB CUDA build.
set -euo pipefail
cd "$(dirname "$0")"
# The interpreter: $PYTHON if set; else the system's own Python 3.11 where it can make a venv
# (Debian's: built with PGO and LTO, libpython linked in; 4-10 % less Python per control tick
# than pyenv's default build, the same trajectories bit for bit: docs/speed.md); else python3.
if [ -z "${PYTHON:-}" ]; then
  PYTHON=python3
  if [ -x /usr/bin/python3.11 ] && /usr/bin/python3.11 -c "import ensurepip, venv" 2>/dev/null; then
    PYTHON=/usr/bin/python3.11
  fi
fi
if [ ! -x .venv/bin/python ]; then
  echo "setup: .venv from $PYTHON ($("$PYTHON" --version 2>&1))" >&2
  "$PYTHON" -m venv .venv
fi
# constraints.txt: the exact versions the committed results were made with
.venv/bin/python -m pip install -q --disable-pip-version-check -c constraints.txt "torch==2.13.0" 2>&1 | grep -v "is ignored" || true
# the third robot is a plugin package of its own (examples/mpgym_ur5e_sdh), installed beside mp-gym
.venv/bin/python -m pip install -q --disable-pip-version-check -c constraints.txt -e ".[dev,ray,train]" -e examples/mpgym_ur5e_sdh 2>&1 | grep -v "is ignored" || true
# Graphviz `dot`: `mp-gym draw -o X.svg|X.png` (optional: .md Mermaid output needs nothing).
# Never fails the setup: skipped where apt-get is missing, not root, or offline.
if ! command -v dot >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  { DEBIAN_FRONTEND=noninteractive apt-get install -y -q graphviz >/dev/null 2>&1 \
    || { apt-get update -q >/dev/null 2>&1 \
         && DEBIAN_FRONTEND=noninteractive apt-get install -y -q graphviz >/dev/null 2>&1; }; } \
    || echo "note: graphviz not installed; mp-gym draw writes .md / .dot only" >&2
fi
.venv/bin/python -c "import mp_gym, mujoco, torch, gymnasium" || { echo "setup failed" >&2; exit 1; }
