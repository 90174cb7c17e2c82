"""The compliant surface of ``task: contact`` in MuJoCo: a static box and one explicit contact pair
between it and the TCP's ball probe (nothing else touches it), whose force law is K_e δ + D_e δ̇.

MuJoCo's contact is a soft constraint. With ``solref`` = (−k, −b) and impedance d (``solimp``
d_min = d_max = d), MuJoCo scales the reference to K = k/d², B = b/d and its reference acceleration
is a_ref = B δ̇ + K d δ = (b δ̇ + k δ)/d (δ the penetration). The solver's normal force is
f = (a_ref − a₀) / (A + R), with A the contact's inverse effective mass, a₀ the acceleration without
the contact and R = (1 − d)/d · Â the regulariser, Â MuJoCo's constant approximation of A
(``efc_diagApprox``: the probe body's ``body_invweight0``). At rest (A f = −a₀) this gives
f = a_ref / R exactly, whatever the arm's pose: so k = K_e R d and b = D_e R d make the static law
f = K_e δ + D_e δ̇. Moving, f = F_spring − r̈/(A + R) (r̈ the contact's acceleration with the ideal
spring): a small impedance (``SURFACE_IMPEDANCE``) keeps that extra inertia (d/(1 − d) Â⁻¹, about 1 %
of the probe's approximate mass) negligible.

Frames as in :mod:`sdlrun.sim.bullet.surface` (the same box: :func:`~sdlrun.sim.spec.surface_box`).
"""

from __future__ import annotations

import numpy as np

from sdlrun.sim.spec import SurfaceSpec

__all__ = ["SURFACE_IMPEDANCE", "add_surface", "pair_geoms", "set_surface_law", "surface_normal_force_N"]

#: d of the probe–surface contact (solimp d_min = d_max)
SURFACE_IMPEDANCE = 0.01
SURFACE, PROBE, PAIR = "surface", "probe", "probe_surface"  # geom, geom, pair names
_RGBA = [0.35, 0.55, 0.75, 1]


def add_surface(mj, ms, body, half_m: np.ndarray, spec: SurfaceSpec, tcp_body: str) -> None:
    """Give ``body`` (an MjsBody at the surface box's centre) the box of half extents ``half_m`` and
    add its contact pair with the probe (the geom of ``tcp_body``) to the MjSpec ``ms``."""
    body.add_geom(name=SURFACE, type=mj.mjtGeom.mjGEOM_BOX, size=[float(h) for h in half_m], rgba=_RGBA, contype=0,
                  conaffinity=0)
    probes = [g for g in ms.geoms if g.parent.name == tcp_body]
    if len(probes) != 1:
        raise ValueError(f"task contact needs one probe geom on {tcp_body!r} (gripper probe radius > 0)")
    probes[0].name = PROBE
    mu = float(spec.friction)
    d = SURFACE_IMPEDANCE
    ms.add_pair(name=PAIR, geomname1=PROBE, geomname2=SURFACE, condim=3, friction=[mu, mu, 0.005, 1e-4, 1e-4],
                solimp=[d, d, 0.001, 0.5, 2.0], solref=[-1.0, -1.0])  # the law is set once compiled


def set_surface_law(model, spec: SurfaceSpec, tcp_body_id: int) -> None:
    """solref = (−K_e R d, −D_e R d) with R = (1 − d)/d · Â, Â the probe body's invweight0 (module docstring)."""
    i = model.pair(PAIR).id
    d = SURFACE_IMPEDANCE
    R = (1.0 - d) / d * float(model.body_invweight0[tcp_body_id, 0])
    model.pair_solref[i] = [-spec.stiffness_N_m * R * d, -spec.damping_Ns_m * R * d]


def pair_geoms(model) -> frozenset[int]:
    """The geom ids of the probe and the surface in a compiled model."""
    return frozenset((model.geom(PROBE).id, model.geom(SURFACE).id))


def surface_normal_force_N(mj, model, data, pair: frozenset[int]) -> float:
    """The total normal force (N) of the probe–surface contacts (``pair``: :func:`pair_geoms`) after the
    last step (0 without contact)."""
    f6 = np.zeros(6)
    total = 0.0
    for i in range(data.ncon):
        c = data.contact[i]
        if int(c.geom1) in pair and int(c.geom2) in pair:
            mj.mj_contactForce(model, data, i, f6)
            total += float(f6[0])
    return total
