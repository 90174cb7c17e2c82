"""The compliant surface of ``task: contact`` in MuJoCo: a static box and one explicit contact pair
between it and the TCP's ball probe (nothing else touches it), whose force law is K_e δ + D_e δ̇.

MuJoCo's contact is a soft constraint: with reference acceleration a_ref = k δ + b δ̇ (``solref`` =
(−k, −b), δ the penetration) and impedance d (``solimp`` d_min = d_max = d), the solver's normal force
is f = (a_ref − a₀) / (A + R), with A the contact's inverse effective mass, a₀ the acceleration
without the contact and R = (1 − d)/d · Â the regulariser, Â MuJoCo's constant approximation of A
(``efc_diagApprox``: the probe body's ``body_invweight0``). At rest (A f = −a₀) this gives
f = (k δ + b δ̇) / R exactly, whatever the arm's pose: so k = K_e R and b = D_e R make the static
law f = K_e δ. Moving, f = F_spring − r̈/(A + R) (r̈ the contact's acceleration with the ideal
spring): a small impedance (``SURFACE_IMPEDANCE``) keeps that extra inertia (d/(1 − d) Â⁻¹, about 1 %
of the probe's approximate mass) negligible.

Frames as in :mod:`sdlrun.sim.contact_surface` (the same box: :func:`~sdlrun.sim.contact_surface.surface_box`).
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.frames import rot_z, transform
from sdlrun.sim.contact_surface import SurfaceSpec, surface_box

__all__ = ["SURFACE_IMPEDANCE", "add_surface", "set_surface_law", "surface_normal_force_N"]

#: d of the probe–surface contact (solimp d_min = d_max)
SURFACE_IMPEDANCE = 0.01
SURFACE, PROBE, PAIR = "surface", "probe", "probe_surface"  # geom, geom, pair names
_RGBA = [0.35, 0.55, 0.75, 1]


def add_surface(mj, ms, T_W_B: np.ndarray, spec: SurfaceSpec, tcp_body: str, body_name: str
                ) -> tuple[list[float], np.ndarray]:
    """Add the surface box (a body ``body_name``) and its contact pair with the probe (the geom of
    ``tcp_body``) to the MjSpec ``ms``; returns the box (half extents, T_W) for the planning scene."""
    half, centre_W, yaw = surface_box(T_W_B, spec)
    body = ms.worldbody.add_body(name=body_name, pos=centre_W.tolist(),
                                 quat=[float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))])
    body.add_geom(name=SURFACE, type=mj.mjtGeom.mjGEOM_BOX, size=half.tolist(), rgba=_RGBA, contype=0, conaffinity=0)
    probes = [g for g in ms.geoms if g.parent.name == tcp_body]
    if len(probes) != 1:
        raise ValueError(f"task contact needs one probe geom on {tcp_body!r} (gripper probe radius > 0)")
    probes[0].name = PROBE
    mu = float(spec.friction)
    d = SURFACE_IMPEDANCE
    ms.add_pair(name=PAIR, geomname1=PROBE, geomname2=SURFACE, condim=3, friction=[mu, mu, 0.005, 1e-4, 1e-4],
                solimp=[d, d, 0.001, 0.5, 2.0], solref=[-1.0, -1.0])  # the law is set once compiled
    return half.tolist(), transform(rot_z(yaw), centre_W)


def set_surface_law(model, spec: SurfaceSpec, tcp_body_id: int) -> None:
    """solref = (−K_e R, −D_e R) with R = (1 − d)/d · Â, Â = the probe body's invweight0 (module docstring)."""
    i = model.pair(PAIR).id
    d = SURFACE_IMPEDANCE
    R = (1.0 - d) / d * float(model.body_invweight0[tcp_body_id, 0])
    model.pair_solref[i] = [-spec.stiffness_N_m * R * d, -spec.damping_Ns_m * R * d]


def surface_normal_force_N(mj, model, data) -> float:
    """The total normal force (N) of the probe–surface contacts after the last step (0 without contact)."""
    probe, surface = model.geom(PROBE).id, model.geom(SURFACE).id
    f6 = np.zeros(6)
    total = 0.0
    for i in range(data.ncon):
        c = data.contact[i]
        if {int(c.geom1), int(c.geom2)} == {probe, surface}:
            mj.mj_contactForce(model, data, i, f6)
            total += float(f6[0])
    return total
