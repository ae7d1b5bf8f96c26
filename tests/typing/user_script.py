"""A typed user script: mypy checks it against seaic's stubs (scripts/lint.sh)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

import seaic


def hold(model: seaic.RobotModel, q: npt.NDArray[np.float64], steps: int) -> float:
    params = seaic.ControllerParams.paper(model.dof)
    params.E_max = 0.5
    ctrl = seaic.Controller(model, params)
    monitor = seaic.EnergyMonitor(model, seaic.MonitorConfig.from_params(params))
    ok: bool = ctrl.set_reference(model.forward_kinematics(q))
    ctrl.reset(q)
    monitor.reset(q)
    for k in range(steps):
        tau: npt.NDArray[np.float64] = ctrl.step(q, np.zeros(model.dof))
        monitor.update(k * params.period, q, np.zeros(model.dof), tau, ctrl.telemetry.potential_energy)
    fault: seaic.Fault = ctrl.telemetry.status.fault_code
    return float(ctrl.telemetry.total_energy) if ok and fault == seaic.Fault.none and monitor.report.ok else -1.0


if __name__ == "__main__":
    print(hold(seaic.lwr4(), np.deg2rad([0, 101.29, 0, 81.86, 0, 70.57, 0]), 10))
