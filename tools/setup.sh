#!/usr/bin/env bash
# Installs everything Erazem needs on a Debian 12 machine: the pinned Debian
# packages (apt-packages.txt), the venv (.venv, requirements.txt) and the
# catkin workspace (catkin_ws). Idempotent: each step is skipped when its
# result is already there and up to date. Every failure names its step.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
STAMP_DIR="$ROOT/.setup-stamps"
mkdir -p "$STAMP_DIR"
# One setup at a time per checkout (parallel make targets, several shells).
exec 9>"$STAMP_DIR/lock"
flock 9

step() { printf '[setup] %s\n' "$*"; }
fail() { printf '[setup] FAILED at step "%s": %s\n' "$1" "$2" >&2; exit 1; }

# ---- 1. Debian packages -----------------------------------------------------
mapfile -t PKGS < <(grep -vE '^\s*(#|$)' apt-packages.txt | sed 's/\s*#.*//')
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  step "apt: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    fail "apt" "not running as root; run 'sudo make setup' or install: ${missing[*]}"
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/tmp/erazem-apt-update.log 2>&1 \
    || fail "apt-get update" "see /tmp/erazem-apt-update.log: $(tail -n 3 /tmp/erazem-apt-update.log)"
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/erazem-apt-install.log 2>&1 \
    || fail "apt-get install" "see /tmp/erazem-apt-install.log: $(tail -n 5 /tmp/erazem-apt-install.log)"
else
  step "apt: all ${#PKGS[@]} Debian packages present"
fi

# ---- 2. venv ----------------------------------------------------------------
if [ ! -x .venv/bin/python ]; then
  step "venv: creating .venv from /usr/bin/python3 (--system-site-packages)"
  /usr/bin/python3 -m venv --system-site-packages .venv \
    || fail "venv" "/usr/bin/python3 -m venv failed (is python3-venv installed?)"
fi
req_hash=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ "$(cat "$STAMP_DIR/requirements" 2>/dev/null)" != "$req_hash" ]; then
  step "pip: installing requirements.txt into .venv"
  find_links=()
  [ -d /opt/wheels ] && find_links=(--find-links /opt/wheels)
  .venv/bin/pip install -q "${find_links[@]}" -r requirements.txt >/tmp/erazem-pip.log 2>&1 \
    || fail "pip install" "see /tmp/erazem-pip.log: $(tail -n 5 /tmp/erazem-pip.log)"
  echo "$req_hash" >"$STAMP_DIR/requirements"
else
  step "pip: requirements unchanged"
fi

# ---- 3. catkin workspace ----------------------------------------------------
# catkin_make keeps the relay of a node script that was renamed or removed; a relay named like its
# package (devel/lib/<pkg>/<pkg>.py) then hides the package's Python module from its other nodes.
for relay in catkin_ws/devel/lib/*/*.py; do
  [ -f "$relay" ] || continue
  script=$(sed -n "s/^python_script = '\(.*\)'\$/\1/p" "$relay")
  if [ -n "$script" ] && [ ! -f "$script" ]; then
    rm -f "$relay" "$STAMP_DIR/catkin"  # and rebuild, so every relay is made afresh
    step "catkin: removed $relay (its script $script is gone)"
  fi
done
# Rebuild when any package.xml, CMakeLists.txt, setup.py, msg/srv/action file changed.
# The venv's python3 (Debian's /usr/bin/python3 in a --system-site-packages venv) goes into the
# devel wrappers' shebangs, so `rosrun` and roslaunch find pip's packages (scipy, cv2, torch) too.
# CATKIN_ENABLE_TESTING: add_rostest registers the integration tests (catkin_ws/src/erazem_tests) for
# `catkin_make run_tests`.
CATKIN_ARGS=(-DPYTHON_EXECUTABLE="$ROOT/.venv/bin/python3" -DCATKIN_ENABLE_TESTING=ON)
ws_hash=$( (echo "${CATKIN_ARGS[*]}"; find catkin_ws/src \( -name package.xml -o -name CMakeLists.txt -o -name setup.py \
  -o -name '*.msg' -o -name '*.srv' -o -name '*.action' \) -print0 | sort -z | xargs -0 sha256sum) | sha256sum | cut -d' ' -f1)
if [ ! -f catkin_ws/devel/setup.bash ] || [ "$(cat "$STAMP_DIR/catkin" 2>/dev/null)" != "$ws_hash" ]; then
  step "catkin: catkin_make in catkin_ws"
  # Debian's ROS CMake modules must see /usr/bin/python3, not a pyenv shim.
  ( cd catkin_ws && PATH="$ROOT/.venv/bin:/usr/bin:/bin:$PATH" \
      catkin_make "${CATKIN_ARGS[@]}" >/tmp/erazem-catkin.log 2>&1 ) \
    || fail "catkin_make" "see /tmp/erazem-catkin.log: $(grep -m5 -iE 'error' /tmp/erazem-catkin.log)"
  echo "$ws_hash" >"$STAMP_DIR/catkin"
else
  step "catkin: workspace up to date"
fi
step "done"
