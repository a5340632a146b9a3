# shellcheck shell=bash
# Source this file (bash) for a shell with the panto_ros environment:
#
#   source tools/env.sh
#
# It activates .venv, sources the colcon workspace (install/setup.bash), puts the venv
# prefix on AMENT_PREFIX_PATH (the PyPI ROS wheels live there), makes sure the libraries
# of the interfaces built here are on LD_LIBRARY_PATH before Python starts (the wheels'
# bootstrapper only adds its own), keeps DDS discovery on this host and puts the panto
# executables (panto, simulator, contact_monitor, ...) on PATH.
# Run tools/setup.sh first (make setup does).

_panto_env_main() {
  local root
  root="$(builtin cd "$(dirname "${BASH_SOURCE[0]}")/.." > /dev/null && pwd)"
  if [[ ! -x "$root/.venv/bin/python" || ! -f "$root/install/setup.bash" ]]; then
    echo "panto env: $root is not set up yet; run tools/setup.sh (or make setup)" >&2
    return 1
  fi

  # shellcheck disable=SC1091
  VIRTUAL_ENV_DISABLE_PROMPT="${VIRTUAL_ENV_DISABLE_PROMPT:-}" source "$root/.venv/bin/activate"
  # shellcheck disable=SC1091
  source "$root/install/setup.bash"

  # Quirk 3: ament_index look-ups (rclpy type supports, std_msgs, ...) need the venv prefix.
  case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:+$AMENT_PREFIX_PATH:}$VIRTUAL_ENV" ;;
  esac
  # Quirk 1: the panto_msgs libraries must be found by the loader from the first exec.
  case ":${LD_LIBRARY_PATH:-}:" in
    *":$root/install/panto_msgs/lib:"*) ;;
    *) export LD_LIBRARY_PATH="$root/install/panto_msgs/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ;;
  esac
  # Empty entries (colcon leaves a trailing ':') would make the loader search the cwd.
  LD_LIBRARY_PATH="$(printf '%s' "$LD_LIBRARY_PATH" | tr -s ':' | sed 's/^://; s/:$//')"
  # ament_python installs console scripts where `ros2 run` looks: lib/panto_ros.
  case ":$PATH:" in
    *":$root/install/panto_ros/lib/panto_ros:"*) ;;
    *) export PATH="$root/install/panto_ros/lib/panto_ros:$PATH" ;;
  esac

  # Discovery stays on this host. The domain id defaults to one derived from the checkout
  # path (1..101), so that two shells of one checkout talk to each other and two checkouts
  # do not; set ROS_DOMAIN_ID yourself to choose another.
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  if [[ -z "${ROS_DOMAIN_ID:-}" ]]; then
    ROS_DOMAIN_ID=$(( $(printf '%s' "$root" | cksum | cut -d' ' -f1) % 101 + 1 ))
    export ROS_DOMAIN_ID
  fi
  export PANTO_ROOT="$root"
}

_panto_env_main
_panto_env_status=$?
unset -f _panto_env_main
if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
  echo "tools/env.sh must be sourced: source tools/env.sh" >&2
  exit 1
fi
# shellcheck disable=SC2317
return "$_panto_env_status" 2>/dev/null || true
