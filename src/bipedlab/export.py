"""Export a catalogue biped as an MJCF or URDF file that MuJoCo and Pinocchio load as they are.

The robot lies in the x-z plane (x forward, z up, gravity -z); every revolute joint turns about
+y, so a positive joint angle turns a body's +z axis toward +x. Bodies, in bipedlab's stance
labelling (``model.links(stance=0)``): the stance chain from the foot up, the torso on the hip
(the top of the last stance segment) and the swing chain hanging from the hip. Each body's
frame sits at its proximal joint (the one nearer the stance foot); the link runs along the
body's ``sy * z`` axis, ``(sx, sy) = (1, 1)`` for the stance links and the torso and
``model.swing_frame`` for the swing links, so the swing legs of every catalogue model hang
along -z.

Reference posture (all joint coordinates zero): bipedlab's ``theta = 0``, i.e. the stance leg
and the torso straight up and the swing leg straight down (for the catalogue's swing frames).

Coordinates. Link k's body turns about +y by ``phi_k = sx_k sy_k theta_k``; a joint angle is
the body's turn relative to its parent, ``q_k = phi_k - phi_parent(k)``: a constant linear map
``q = T theta`` (:func:`coordinate_map`). Hence ``D_theta = T^T M T`` and
``(h + G)_theta = T^T b`` for the exported model's mass matrix ``M`` and bias forces ``b``,
and joint torques ``tau = T^-T Q`` for generalized forces ``Q`` in theta coordinates.

Bases. ``pinned``: the stance foot is a revolute joint to the world at the origin.
``floating``: the stance foot is free in the plane, ``base_x`` (prismatic x) then ``base_z``
(prismatic z) before that revolute joint; the coordinates are then
``q = (x_b, z_b, T theta)``, with ``(x_b, z_b)`` the stance foot, i.e. bipedlab's flight
coordinates ``(theta, x_b, y_b)`` mapped by an ``(n + 2) x (n + 2)`` matrix.

The floating URDF needs one concession: URDF has one joint per link, and MuJoCo refuses the
massless links between the prismatic joints, so they carry a placeholder ``1e-12`` kg (the
MJCF puts the three base joints in the stance body and is exact).

URDF carries no gravity; both MuJoCo and Pinocchio default to (0, 0, -9.81), the catalogue's
value (the MJCF states ``model.gravity`` explicitly). No collision geometry is written; the
MJCF's visual capsules have contacts disabled.
"""

from __future__ import annotations

import numpy as np

from . import models

FORMATS = ("mjcf", "urdf")
BASES = ("pinned", "floating")
_LIMIT = 100.0  # URDF revolute limits (rad), wide enough never to engage


# Placeholder mass (kg) and inertia of the two links between the prismatic base joints of the
# floating URDF: MuJoCo refuses massless moving bodies. They never rotate, so only the mass
# enters, adding _EPS to the base's translational inertia (~1e-13 relative for the catalogue).
_EPS = 1e-12


def _f(x) -> str:
    return repr(float(x))


def _check(fmt: str | None, base: str) -> None:
    if fmt is not None and fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; known formats: {', '.join(FORMATS)}")
    if base not in BASES:
        raise ValueError(f"unknown base {base!r}; known bases: {', '.join(BASES)}")


def _layout(model):
    """(links, parent indices, link frames (n, 2), body names) in the stance labelling."""
    links = model.links(0)
    n, torso = len(links), len(model.legs[0])
    parent = [-1] + [i - 1 for i in range(1, torso + 1)] + [torso - 1]
    parent += [i - 1 for i in range(torso + 2, n)]
    frames = np.ones((n, 2))
    frames[torso + 1 :] = model.swing_frame
    names = [f"stance_{s.name}" for s in links[:torso]] + ["torso"]
    names += [f"swing_{s.name}" for s in links[torso + 1 :]]
    return links, parent, frames, names


def joint_names(model, base: str = "pinned") -> list[str]:
    """The exported joints, in the order of the coordinates ``q`` of :func:`coordinate_map`."""
    _check(None, base)
    _, _, _, names = _layout(model)
    revolute = [f"q{k}_{name}" for k, name in enumerate(names)]
    return (["base_x", "base_z"] if base == "floating" else []) + revolute


def coordinate_map(model, fmt: str = "mjcf", base: str = "pinned"):
    """``(T, offset)`` with ``q_export = T @ x + offset`` (and ``v_export = T @ dx``).

    ``x`` is bipedlab's ``theta`` for the pinned base and its flight coordinates
    ``(theta, x_b, y_b)`` (stance foot position, y up) for the floating base. The map is the
    same for both formats; ``offset`` is zero, the reference posture being ``theta = 0``.
    """
    _check(fmt, base)
    _, parent, frames, _ = _layout(model)
    n = len(parent)
    slope = frames[:, 0] * frames[:, 1]
    T = np.zeros((n, n))
    for i, p in enumerate(parent):
        T[i, i] = slope[i]
        if p >= 0:
            T[i, p] -= slope[p]
    if base == "pinned":
        return T, np.zeros(n)
    Ta = np.zeros((n + 2, n + 2))
    Ta[0, n] = Ta[1, n + 1] = 1.0
    Ta[2:, :n] = T
    return Ta, np.zeros(n + 2)


def _bodies(model):
    """Per body: (name, parent index, offset of its joint along the parent's z, sign, segment)."""
    links, parent, frames, names = _layout(model)
    out = []
    for i, seg in enumerate(links):
        p = parent[i]
        pos = 0.0 if p < 0 else frames[p, 1] * links[p].length
        sy = frames[i, 1]
        com = seg.com if sy == 1 else seg.length - seg.com  # com is measured from the lower end
        out.append((names[i], p, pos, sy, seg, com))
    return out


def _header(model, base: str) -> str:
    return (
        f"bipedlab model {model.name!r} ({model.source}), {base} base, planar in x-z (z up), "
        "revolute joints about +y. All joints at zero = bipedlab's theta = 0: stance leg and "
        "torso straight up, swing leg along the swing frame's sy*z (down). q = T theta "
        "(bipedlab.export.coordinate_map)."
    ).replace("--", "-")


def to_mjcf(model, base: str = "pinned") -> str:
    _check("mjcf", base)
    bodies = _bodies(model)
    joints = joint_names(model, base)[-len(bodies) :]
    children = {i: [j for j, b in enumerate(bodies) if b[1] == i] for i in range(-1, len(bodies))}

    def body(i, indent):
        name, _, pos, sy, seg, com = bodies[i]
        pad = " " * indent
        lines = [f'{pad}<body name="{name}" pos="0 0 {_f(pos)}">']
        if i == 0 and base == "floating":
            lines.append(f'{pad}  <joint name="base_x" type="slide" axis="1 0 0"/>')
            lines.append(f'{pad}  <joint name="base_z" type="slide" axis="0 0 1"/>')
        lines.append(f'{pad}  <joint name="{joints[i]}" type="hinge" axis="0 1 0"/>')
        lines.append(
            f'{pad}  <inertial pos="0 0 {_f(sy * com)}" mass="{_f(seg.mass)}" '
            f'diaginertia="{_f(seg.inertia)} {_f(seg.inertia)} {_f(seg.inertia)}"/>'
        )
        lines.append(
            f'{pad}  <geom type="capsule" fromto="0 0 0 0 0 {_f(sy * seg.length)}" size="0.02" '
            'contype="0" conaffinity="0" mass="0"/>'
        )
        lines += [body(j, indent + 2) for j in children[i]]
        lines.append(f"{pad}</body>")
        return "\n".join(lines)

    return f"""<mujoco model="{model.name}">
  <!-- {_header(model, base)} -->
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option gravity="0 0 {_f(-model.gravity)}">
    <flag contact="disable"/>
  </option>
  <default>
    <joint damping="0" armature="0" frictionloss="0" limited="false"/>
  </default>
  <worldbody>
{body(0, 4)}
  </worldbody>
</mujoco>
"""


def to_urdf(model, base: str = "pinned") -> str:
    _check("urdf", base)
    bodies = _bodies(model)
    joints = joint_names(model, base)[-len(bodies) :]
    out = [f'<?xml version="1.0"?>\n<robot name="{model.name}">', f"  <!-- {_header(model, base)} -->"]
    out.append('  <link name="base"/>')
    root = "base"
    if base == "floating":
        e = _f(_EPS)
        for jname, axis in (("base_x", "1 0 0"), ("base_z", "0 0 1")):
            out += [
                f'  <joint name="{jname}" type="prismatic">',
                f'    <parent link="{root}"/>\n    <child link="{jname}_link"/>',
                f'    <origin xyz="0 0 0"/>\n    <axis xyz="{axis}"/>',
                f'    <limit lower="{_f(-1e6)}" upper="{_f(1e6)}" effort="0" velocity="0"/>',
                "  </joint>",
                f'  <link name="{jname}_link">',
                f'    <inertial>\n      <mass value="{e}"/>',
                f'      <inertia ixx="{e}" ixy="0" ixz="0" iyy="{e}" iyz="0" izz="{e}"/>',
                "    </inertial>\n  </link>",
            ]
            root = f"{jname}_link"
    for i, (name, p, pos, sy, seg, com) in enumerate(bodies):
        I = f"{_f(seg.inertia)}"
        out += [
            f'  <joint name="{joints[i]}" type="revolute">',
            f'    <parent link="{root if p < 0 else bodies[p][0]}"/>\n    <child link="{name}"/>',
            f'    <origin xyz="0 0 {_f(pos)}"/>\n    <axis xyz="0 1 0"/>',
            f'    <limit lower="{_f(-_LIMIT)}" upper="{_f(_LIMIT)}" effort="0" velocity="0"/>',
            "  </joint>",
            f'  <link name="{name}">',
            f'    <inertial>\n      <origin xyz="0 0 {_f(sy * com)}"/>\n      <mass value="{_f(seg.mass)}"/>',
            f'      <inertia ixx="{I}" ixy="0" ixz="0" iyy="{I}" iyz="0" izz="{I}"/>\n    </inertial>',
            "    <visual>",
            f'      <origin xyz="0 0 {_f(sy * seg.length / 2)}"/>',
            f'      <geometry><cylinder radius="0.02" length="{_f(seg.length)}"/></geometry>',
            "    </visual>",
            "  </link>",
        ]
    out.append("</robot>\n")
    return "\n".join(out)


def export(name_or_model, fmt: str = "mjcf", base: str = "pinned") -> str:
    """The model (a catalogue name or a BipedModel) as MJCF or URDF text."""
    if fmt is None:  # _check lets None through for joint_names; here it would have written URDF unasked
        raise ValueError(f"export needs a format; known formats: {', '.join(FORMATS)}")
    _check(fmt, base)
    model = models.get(name_or_model) if isinstance(name_or_model, str) else name_or_model
    if not isinstance(model, models.BipedModel):
        raise ValueError(f"export takes a model name or a BipedModel, got {type(model).__name__} {model!r}")
    return to_mjcf(model, base) if fmt == "mjcf" else to_urdf(model, base)
