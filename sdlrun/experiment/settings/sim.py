"""Settings of the simulated world (``sdlrun.sim``, ``sdlrun.robot``): world, gripper, camera."""

from __future__ import annotations

import math

from sdlrun.choices import Task
from sdlrun.core.dynamics.contact import ContactGeometry
from sdlrun.core.sensors.depth_sensor import DepthSensorSpec
from sdlrun.experiment.schema import Experiment
from sdlrun.robot.description import GripperSpec
from sdlrun.sim.spec import CameraSpec, SurfaceSpec, WorldSpec

__all__ = ["camera_spec", "gripper_spec", "surface_spec", "world_spec"]


def gripper_spec(exp: Experiment) -> GripperSpec:
    """The gripper; ``task: contact`` adds the ball probe at the TCP."""
    g = exp.gripper
    probe = exp.contact.probe_radius_m if exp.task is Task.CONTACT else 0.0
    return GripperSpec(stroke_m=g.stroke_m, body_mass_kg=g.mass_kg, finger_mass_kg=g.finger_mass_kg,
                       probe_radius_m=probe)


def surface_spec(exp: Experiment, geometry: ContactGeometry) -> SurfaceSpec:
    """The compliant surface of ``task: contact`` at ``geometry``
    (:func:`sdlrun.core.dynamics.contact.contact_geometry`)."""
    c = exp.contact
    return SurfaceSpec(tuple(geometry.surface_point_B_m.tolist()), tuple(geometry.normal_B.tolist()),
                       c.stiffness_N_m, c.damping_Ns_m, c.friction)


def world_spec(exp: Experiment) -> WorldSpec:
    r = exp.robot
    return WorldSpec(
        dt_s=exp.sim.dt_s,
        base_position_m=r.base_position_m,
        base_yaw_rad=math.radians(r.base_yaw_deg),
        mount_height_m=r.mount_height_m,
        start_joints_rad=r.start_joints_rad,
        gripper=gripper_spec(exp),
        solver_iterations=exp.sim.solver_iterations,
        joint_friction_Nm=_per_joint(r.joint_friction_Nm),
        joint_damping_Nms=_per_joint(r.joint_damping_Nms),
        gui=exp.sim.gui,
        engine=str(exp.sim.engine),
    )


def _per_joint(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v) if isinstance(v, tuple) else (float(v),) * 6


def camera_spec(exp: Experiment) -> CameraSpec:
    """The camera with its noise scaled by ``trials.camera_noise_scale``."""
    c = exp.camera
    s = exp.trials.camera_noise_scale
    d = c.depth
    depth = DepthSensorSpec(baseline_m=d.baseline_m, subpixel=d.subpixel * s, focal_px=d.focal_px, min_z_m=d.min_z_m,
                            edge_invalid_px=d.edge_invalid_px, edge_jump_m=d.edge_jump_m,
                            dark_threshold=d.dark_threshold, specular_threshold=d.specular_threshold)
    return CameraSpec(width=c.width, height=c.height, fov_v_deg=c.fov_v_deg, near_m=c.near_m, far_m=c.far_m,
                      depth_noise_std_m=c.depth_noise_std_m * s, pixel_noise_std=c.pixel_noise_std * s, depth=depth)
