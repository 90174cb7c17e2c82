"""What the control loop is given: a reference to track, a force source to apply, a monitor to obey.

Structural types (``typing.Protocol``): anything with the method qualifies. All vectors are in the
robot base frame B; positions in m, velocities in m/s, forces in N, angular rates in rad/s.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

__all__ = ["ForceSource", "Monitor", "Reference"]


class Reference(Protocol):
    """The nominal motion x_d(t) (e.g. :class:`~sdlrun.core.motion.trajectory.HoldPose`,
    :class:`~sdlrun.control.reference.JointPathReference`)."""

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(p_d (3,), v_d (3,), R_d (3, 3), ω_d (3,)) at segment time t_s."""
        ...


class ForceSource(Protocol):
    """The external force on the tool (e.g. :class:`~sdlrun.core.dynamics.forces.ForceProfile`, a simulated hand)."""

    def at(self, t_s: float, p_m: np.ndarray, v_m_s: np.ndarray) -> np.ndarray:
        """Force (3,) at execution time t_s, given the TCP position p_m and velocity v_m_s."""
        ...


class Monitor(Protocol):
    """Watches a segment with what the controller sees; a returned reason ends the segment (``stopped``)."""

    def __call__(self, t_s: float, p_base_tcp: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        ...
