# Source me: puts the HSI Lab venv and built workspace on the environment, and keeps DDS on
# loopback. `source scripts/env.sh --no-workspace` skips the workspace (used during set-up).
_HSI_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export VIRTUAL_ENV="$_HSI_ROOT/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
# DDS traffic never leaves this machine (SPEC.md section 3).
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# Many small numpy processes share 2 cores: multithreaded BLAS only adds contention.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
# Reliable writers heartbeat every 20 ms (config/fastdds.xml) so acknowledgements are prompt.
export FASTRTPS_DEFAULT_PROFILES_FILE="$_HSI_ROOT/config/fastdds.xml"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( ($$ % 100) + 101 ))}"
if [[ "${1:-}" != "--no-workspace" && -f "$_HSI_ROOT/ros_ws/install/setup.sh" ]]; then
  # colcon's setup.sh uses unset variables; relax nounset while sourcing it.
  _hsi_u=$(set +o | grep nounset); set +u
  COLCON_CURRENT_PREFIX="$_HSI_ROOT/ros_ws/install" . "$_HSI_ROOT/ros_ws/install/setup.sh"
  eval "$_hsi_u"
fi
export PATH="$_HSI_ROOT/ros_ws/install/hsi_acquisition/lib/hsi_acquisition:$PATH"
unset _HSI_ROOT
