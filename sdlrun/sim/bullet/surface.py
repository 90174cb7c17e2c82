"""The compliant surface of ``task: contact``, as a PyBullet soft contact.

The surface is a static box whose contact carries a stiffness K_e and damping D_e
(``changeDynamics(contactStiffness, contactDamping)``): Bullet then solves each contact point
as an implicit spring-damper (its ERP/CFM from K_e, D_e and the step), so the normal force
at one point is F_n = K_e δ + D_e δ̇ for a penetration δ (measured on this machine: within 0.2 %
at K_e = 5·10³ N/m; a ~10 µm offset in δ at 10⁵ N/m). Bullet gives *each* contact point that
stiffness, so a flat face on a flat face (four points) would be 4 K_e: the tool touches with
the ball probe at the TCP only (one point), the fingers and the gripper body are filtered out
of the surface's collisions. The box is 0.1 m thick so that a soft surface never lets the
probe through.

Frames: the surface is given in the robot base frame B by a point on its face and its outward
normal; the box is built in the world frame W through ``T_W_B``.
"""

from __future__ import annotations

from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.bullet.tuples import contact_points
from sdlrun.sim.spec import SurfaceSpec, surface_box

__all__ = ["add_surface", "surface_normal_force_N"]

def add_surface(world, spec: SurfaceSpec) -> int:
    """Build the surface in ``world`` (a :class:`sdlrun.sim.bullet.world.World`); returns its body id.
    Only the robot's TCP link (the probe) collides with it."""
    c = world.cid
    half, centre_W, yaw = surface_box(world.T_W_B, spec)
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half.tolist(), physicsClientId=c)
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half.tolist(), rgbaColor=[0.35, 0.55, 0.75, 1],
                               physicsClientId=c)
    q = pb.getQuaternionFromEuler((0.0, 0.0, yaw))
    body = pb.createMultiBody(0, col, vis, centre_W.tolist(), q, physicsClientId=c)
    pb.changeDynamics(body, -1, contactStiffness=float(spec.stiffness_N_m), contactDamping=float(spec.damping_Ns_m),
                      lateralFriction=float(spec.friction), restitution=0.0, physicsClientId=c)
    for j in range(-1, pb.getNumJoints(world.robot, physicsClientId=c)):
        if j != world.tcp_idx:
            pb.setCollisionFilterPair(world.robot, body, j, -1, 0, physicsClientId=c)
    world.static_boxes.append(("surface", half.tolist(), transform(rot_z(yaw), centre_W)))
    return body


def surface_normal_force_N(world, body: int) -> float:
    """The engine's total normal force (N) between the robot and the surface after the last step
    (the sum over contact points; 0 without contact)."""
    pts = contact_points(pb.getContactPoints(world.robot, body, physicsClientId=world.cid))
    return float(sum(p.normal_force_N for p in pts if p.distance_m < 0.0))
