# Source this file (bash) to work with Erazem: it activates the venv and the
# catkin devel space. Every Makefile target and every test uses it.
_erazem_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ ! -f "$_erazem_root/.venv/bin/activate" ] || [ ! -f "$_erazem_root/catkin_ws/devel/setup.bash" ]; then
  echo "env.sh: Erazem is not set up yet; run 'make setup' in $_erazem_root" >&2
  return 1 2>/dev/null || exit 1
fi
# Debian's ROS lives in /usr; keep /usr/bin ahead of pyenv shims and the like.
export PATH="/usr/bin:$PATH"
# shellcheck disable=SC1091
source "$_erazem_root/.venv/bin/activate"
# shellcheck disable=SC1091
source "$_erazem_root/catkin_ws/devel/setup.bash"
export ERAZEM_ROOT="$_erazem_root"
export ROS_PACKAGE_PATH="$_erazem_root:$ROS_PACKAGE_PATH"
export ROS_HOME="${ROS_HOME:-$_erazem_root/.ros}"
export PYTHONDONTWRITEBYTECODE=1
# Thread pools sized on purpose: on 2 cores a numpy/OpenBLAS worker thread of each node spun on
# sched_yield between calls (the localiser cost 212 ms of CPU per update, 17 ms with one thread;
# docs/setup.md). Every node is single-threaded numerically; the many nodes use the cores. Override here.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
export MKL_NUM_THREADS="${MKL_NUM_THREADS:-1}"
unset _erazem_root
