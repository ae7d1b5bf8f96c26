"""Command line: ``seaic demo`` (or ``python -m seaic demo``)."""
from __future__ import annotations

import argparse
import sys

import numpy as np


def _demo() -> int:
    import seaic

    model = seaic.lwr4()
    q = np.deg2rad([0.0, 101.29, 0.0, 81.86, 0.0, 70.57, 0.0])  # well-conditioned posture (parameters.md)
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    print(f"{model!r}: joints {', '.join(model.joint_names)}")
    print("q (deg):", np.rad2deg(q))
    print("tip pose H_t^0:\n", model.forward_kinematics(q))
    print("mass matrix M(q) (kg m^2):\n", model.mass_matrix(q))
    print("gravity torques G(q) (N m):", model.gravity_torques(q))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="seaic", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="load the LWR 4+ and print its pose, mass matrix and gravity torques")
    args = parser.parse_args(argv)
    if args.command == "demo":
        return _demo()
    return 2


if __name__ == "__main__":
    sys.exit(main())
