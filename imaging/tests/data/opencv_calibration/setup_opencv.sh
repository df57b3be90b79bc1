#!/usr/bin/env bash
# Installs OpenCV (opencv-python-headless, pinned) into the peers' venv of ../shared/peers/setup.sh,
# for make_opencv_fixture.py and benches/calibration_peer.py. Idempotent: nothing is downloaded
# when the pinned version is already there. Not needed by CI: the fixtures it makes are committed.
# The last line printed is the venv's python.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
SHARED="${CLIP_SHARED:-$HERE/../../../../../shared}"
PY="$(bash "$SHARED/peers/setup.sh" | tail -n 1)"
WANT=4.14.0.94
HAVE="$("$PY" -c 'from importlib.metadata import version; print(version("opencv-python-headless"))' 2>/dev/null || true)"
if [ "$HAVE" != "$WANT" ]; then
  echo "installing opencv-python-headless==$WANT (have: ${HAVE:-none})" >&2
  # --no-deps: its one dependency, numpy, is pinned by the peers' setup.
  "$PY" -m pip install --disable-pip-version-check --no-deps "opencv-python-headless==$WANT"
fi
"$PY" -c "import cv2" >&2
echo "$PY"
