"""``python -m exo_envs`` (or ``exo-envs``): the registered environments, their versions and
what each is, and the installed optional extras."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

import gymnasium as gym

from exo_envs import ASSIST_WALK, BRAKE_WALK, EXO_WALK_3D, IMPULSIVE_WALK
from exo_envs.optional import EXTRAS, installed

ABOUT = {
    IMPULSIVE_WALK: "planar 7-link biped, alone or in a passive exoskeleton; impulsive double support [AF17]",
    ASSIST_WALK: "the biped in the actuated walking-assist device, two closed kinematic loops [A15]",
    EXO_WALK_3D: "3-D 4-DoF-per-leg exoskeleton on the ZMP gait + prioritised IK, PyBullet [SSU]",
    BRAKE_WALK: "the planar biped driven by joint torques at control_hz, knee brakes by rule or learned [AF17]",
}


def main(argv=None) -> int:
    try:
        release = version("exo-gym")
    except PackageNotFoundError:  # run from a checkout that is not installed
        release = "not installed"
    print(f"exo-gym {release}, gymnasium {gym.__version__}")
    for env_id, about in ABOUT.items():
        spec = gym.spec(env_id)
        batched = " (+ vector entry point)" if spec.vector_entry_point else ""
        print(f"  {env_id}  v{spec.version}{batched}: {about}")
    extras = {}
    for module, extra in EXTRAS.items():
        extras.setdefault(extra, []).append(installed(module))
    print("extras: " + ", ".join(f"{e} {'installed' if all(ok) else 'missing'}" for e, ok in extras.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
