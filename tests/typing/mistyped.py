"""Deliberately mistyped calls: mypy must report each (tests/python/test_typing.py)."""

import numpy as np

import seaic

model = seaic.lwr4()
params = seaic.ControllerParams(E_max="1 J")  # a str for a float
ctrl = seaic.Controller(model)  # params missing
steps: int = model.dof()  # dof is a property, not a method
seaic.RobotModel.from_urdf_file(seaic.LWR4_URDF, "lwr_base_link")  # tip_link missing
ctrl.set_energy_limit(np.zeros(3), True)  # one argument too many
