"""Column layout of ``timeseries.csv`` (one row per control period). Units in every name.

Positions are of the TCP in the robot base frame: actual ``x``, nominal ``xd``, commanded ``xcmd``
(eq13); ``fext`` is the applied force (ground truth, metrics only), ``fmeas`` the sensor estimate the
controller saw; ``dxadm`` is the admittance state Δx; ``phase`` numbers the execution phase
(:data:`PHASES`).
"""

#: execution phases, in the order a grasp trial passes them (``task: hold`` is all ``hold``)
PHASES: tuple[str, ...] = ("hold", "transit", "recover", "approach", "close", "lift", "grasp_hold")

_XYZ = ("x", "y", "z")
COLUMNS: tuple[str, ...] = (
    ("t_s", "x_m", "y_m", "z_m")
    + tuple(f"xd_{a}_m" for a in _XYZ)
    + tuple(f"xcmd_{a}_m" for a in _XYZ)
    + tuple(f"fext_{a}_N" for a in _XYZ)
    + tuple(f"fmeas_{a}_N" for a in _XYZ)
    + tuple(f"q{i}_rad" for i in range(1, 7))
    + tuple(f"qd{i}_rad_s" for i in range(1, 7))
    + tuple(f"tau{i}_Nm" for i in range(1, 7))
    + tuple(f"dxadm_{a}_m" for a in _XYZ)
    + ("phase",)
)
N_COLUMNS = len(COLUMNS)
