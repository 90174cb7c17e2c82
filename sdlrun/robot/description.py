"""Robot description: airo-models' UR5e URDF with a Hand-E-like parallel gripper on tool0.

The generated URDF is written once per (gripper parameters) into a cache directory with absolute
mesh paths, and the *same file* is loaded by PyBullet and by pinocchio, so both models agree.

Changes to the airo URDF, all explicit:
* ``drake:acceleration`` attributes are dropped (their XML prefix is unbound);
* the links without ``<inertial>`` (``base``, ``flange``, ``tool0``) get a 1e-5 kg inertial:
  PyBullet would silently give them 1 kg each (2 kg of phantom mass at the wrist) while
  pinocchio gives them none;
* a gripper is appended on tool0: a body box (``gripper_body``), two prismatic fingers
  (``finger_left``/``finger_right``, 0..stroke/2 each, opening along tool0 x) and a massless
  ``tcp`` frame between the fingertips, ``TCP_OFFSET_M`` along tool0 z.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path

from sdlrun.robot.ur5e import TCP_JOINT, TCP_LINK

BODY_SIZE_M = (0.075, 0.09, 0.10)  # Hand-E-like body, along tool0 x, y, z
FINGER_SIZE_M = (0.012, 0.022, 0.045)
TINY_KG = 1e-5


@dataclass(frozen=True)
class GripperSpec:
    """The parallel gripper (from the config by :func:`sdlrun.experiment.settings.gripper_spec`)."""

    stroke_m: float  # full opening
    body_mass_kg: float
    finger_mass_kg: float  # each
    probe_radius_m: float = 0.0  # > 0: a sphere centred at the TCP, the contact geometry of task: contact

    @property
    def tcp_offset_m(self) -> float:
        """tool0 → TCP distance along tool0 z: body height plus 3/4 of the finger length."""
        return BODY_SIZE_M[2] + 0.75 * FINGER_SIZE_M[2]


def ur5e_urdf_path() -> Path:
    import airo_models

    return Path(airo_models.get_urdf_path("ur5e"))


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> str:
    ixx, iyy, izz = (m / 12 * (sy**2 + sz**2), m / 12 * (sx**2 + sz**2), m / 12 * (sx**2 + sy**2))
    return f'<inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>'


def _tiny_inertial() -> str:
    inertia = '<inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>'
    return f'<inertial><mass value="{TINY_KG}"/>{inertia}</inertial>'


def _box_link(name: str, size: tuple[float, float, float], mass: float, xyz: str, rgba: str) -> str:
    sx, sy, sz = size
    geom = f'<geometry><box size="{sx} {sy} {sz}"/></geometry>'
    material = f'<material name="{name}_m"><color rgba="{rgba}"/></material>'
    return f"""
    <link name="{name}">
        <visual><origin xyz="{xyz}" rpy="0 0 0"/>{geom}{material}</visual>
        <collision><origin xyz="{xyz}" rpy="0 0 0"/>{geom}</collision>
        <inertial><origin xyz="{xyz}" rpy="0 0 0"/><mass value="{mass}"/>{_box_inertia(mass, sx, sy, sz)}</inertial>
    </link>"""


def _probe(radius_m: float) -> str:
    """A ball probe at the TCP (between the open fingers; it protrudes past the fingertips)."""
    if radius_m <= 0.0:
        return ""
    return f'<collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="{radius_m}"/></geometry></collision>'


def gripper_xml(spec: GripperSpec) -> str:
    bx, by, bz = BODY_SIZE_M
    fx, fy, fz = FINGER_SIZE_M
    half = spec.stroke_m / 2
    fingers = ""
    for name, sign in (("finger_left", 1.0), ("finger_right", -1.0)):
        # finger origin at the body face; closed fingers touch at x = 0 (pad faces at ±0)
        fingers += _box_link(name, FINGER_SIZE_M, spec.finger_mass_kg, f"{sign * fx / 2} 0 {fz / 2}",
                             "0.2 0.2 0.2 1")
        fingers += f"""
    <joint name="{name}_joint" type="prismatic">
        <parent link="gripper_body"/><child link="{name}"/>
        <origin xyz="0 0 {bz}" rpy="0 0 0"/><axis xyz="{sign} 0 0"/>
        <limit lower="0" upper="{half}" effort="{200.0}" velocity="0.15"/>
    </joint>"""
    return f"""
    <!-- sdlrun: Hand-E-like parallel gripper (body {bx}x{by}x{bz} m, stroke {spec.stroke_m} m) -->
    {_box_link("gripper_body", BODY_SIZE_M, spec.body_mass_kg, f"0 0 {bz / 2}", "0.15 0.15 0.18 1")}
    <joint name="tool0-gripper" type="fixed">
        <parent link="tool0"/><child link="gripper_body"/><origin xyz="0 0 0" rpy="0 0 0"/>
    </joint>{fingers}
    <link name="{TCP_LINK}">{_tiny_inertial()}{_probe(spec.probe_radius_m)}</link>
    <joint name="{TCP_JOINT}" type="fixed">
        <parent link="gripper_body"/><child link="{TCP_LINK}"/><origin xyz="0 0 {spec.tcp_offset_m}" rpy="0 0 0"/>
    </joint>
"""


def build_robot_urdf(spec: GripperSpec, cache_dir: Path | None = None) -> Path:
    """Write (once) and return the path of the UR5e + gripper URDF."""
    src = ur5e_urdf_path()
    text = src.read_text()
    mesh_dir = src.parent
    text = re.sub(r'filename="(?!/)([^"]+)"', lambda m: f'filename="{mesh_dir / m.group(1)}"', text)
    text = re.sub(r'\s+drake:\w+="[^"]*"', "", text)  # unbound XML prefix; not used by either model
    for name in ("base_link", "base", "flange", "tool0"):  # massless frames: PyBullet warns without inertia
        text = text.replace(f'<link name="{name}"/>', f'<link name="{name}">{_tiny_inertial()}</link>')
    text = text.replace("</robot>", gripper_xml(spec) + "</robot>")
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    from sdlrun.cache import cache_dir as user_cache
    from sdlrun.cache import write_cached

    root = Path(cache_dir) if cache_dir is not None else user_cache()
    out = root / f"ur5e_gripper_{digest}.urdf"
    if not out.exists():
        root.mkdir(parents=True, exist_ok=True)
        write_cached(out, text.encode())
    return out
