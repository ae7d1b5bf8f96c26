"""seaic-fri-host's parameters from Python: ``write_host_params(params, path)`` writes the ``--params FILE.json`` the
host reads (cpp/apps/params_json.hpp: ControllerParams' plain fields by name, from the C++ list
``for_each_plain_params_field``), ``read_host_params(path)`` asks the host what it made of one
(``seaic-fri-host --print-params``). The host does not read payload, body_region, contact or zones from a file:
a params whose are not the defaults is refused rather than silently run without them."""

from __future__ import annotations

import json
import os
import subprocess
from typing import Any, Optional

import numpy as np

from .. import _core
from ..harness import json_default

#: ControllerParams fields the host does not read from a file (structures of their own).
NOT_READ = ("payload", "body_region", "contact", "zones")


def fri_host_executable() -> str:
    """The seaic-fri-host shipped in this package (seaic/bin/)."""
    return os.path.join(os.path.dirname(os.path.dirname(__file__)), "bin", "seaic-fri-host")


def _plain(value: Any) -> Any:
    """A params value as JSON takes it: the tank policy by name, numpy values as ``json_default`` makes them."""
    if isinstance(value, _core.TankPolicy):
        return value.name
    return json_default(value) if isinstance(value, (np.ndarray, np.generic)) else value


def _unread_differs(params: _core.ControllerParams, default: _core.ControllerParams) -> list[str]:
    p, d = params.as_dict(), default.as_dict()
    differs = []
    payload = p["payload"]
    if payload.mass != 0.0 or np.any(np.asarray(payload.com) != 0) or np.any(np.asarray(payload.inertia) != 0):
        differs.append("payload")
    if p["body_region"] is not None:
        differs.append("body_region")
    if len(p["zones"]) > 0:
        differs.append("zones")
    ours, theirs = p["contact"].as_dict(), d["contact"].as_dict()
    if any(not np.array_equal(np.asarray(ours[k], dtype=object), np.asarray(theirs[k], dtype=object)) for k in ours):
        differs.append("contact")
    return differs


def host_params_dict(params: _core.ControllerParams) -> dict:
    """``params``' plain fields as the JSON object seaic-fri-host reads. @throws ValueError naming a field the host
    does not read (payload, body_region, contact, zones) that is not its default."""
    differs = _unread_differs(params, _core.ControllerParams.paper(max(1, len(np.asarray(params.B)))))
    if differs:
        raise ValueError(
            f"{', '.join(differs)}: seaic-fri-host does not read these from --params; set them in C++ "
            "(seaic::hw::ControlLoop) or leave them at their defaults"
        )
    return {k: _plain(v) for k, v in params.as_dict().items() if k not in NOT_READ}


def write_host_params(params: _core.ControllerParams, path: str | os.PathLike) -> None:
    """Writes ``params`` as seaic-fri-host's ``--params`` file. @throws ValueError as host_params_dict."""
    with open(path, "w") as f:
        json.dump(host_params_dict(params), f, indent=1)
        f.write("\n")


def read_host_params(path: Optional[str | os.PathLike] = None, executable: Optional[str] = None) -> dict:
    """What seaic-fri-host runs with given ``--params path`` (None: its defaults), from ``--print-params``.
    @throws RuntimeError with the host's message if it refuses the file."""
    args = [executable or fri_host_executable(), "--print-params"]
    if path is not None:
        args += ["--params", os.fspath(path)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=60)
    if done.returncode != 0:
        raise RuntimeError(done.stderr.strip() or f"seaic-fri-host exited with {done.returncode}")
    return json.loads(done.stdout)
