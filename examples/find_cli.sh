# Sourced by the example scripts: `obs-mujoco` is the command of the active environment or, when
# none is active, the one in the checkout's .venv/ (the README's set-up); else a one-line error.
_obs_mujoco_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if ! command -v obs-mujoco >/dev/null 2>&1; then
  if [ -x "$_obs_mujoco_root/.venv/bin/obs-mujoco" ]; then
    obs-mujoco() { "$_obs_mujoco_root/.venv/bin/obs-mujoco" "$@"; }
  else
    echo "error: obs-mujoco not found: activate its environment (source .venv/bin/activate) or run the README's set-up command" >&2
    exit 127
  fi
fi
