#!/usr/bin/env bash
# The project's activation: `source env.sh` in a shell, or `./env.sh <command...>`.
# Activates .venv and makes it a complete ament prefix: the ROS wheels set
# LD_LIBRARY_PATH but not AMENT_PREFIX_PATH, without which ament_index_python raises.
_shipsim_root=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [ ! -x "$_shipsim_root/.venv/bin/python" ]; then
  echo "env.sh: no .venv in $_shipsim_root; run 'make install' first" >&2
  return 1 2>/dev/null || exit 1
fi
source "$_shipsim_root/.venv/bin/activate"
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$VIRTUAL_ENV:"*) ;;
  *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
unset _shipsim_root
if [ "${BASH_SOURCE[0]}" = "$0" ] && [ $# -gt 0 ]; then exec "$@"; fi
