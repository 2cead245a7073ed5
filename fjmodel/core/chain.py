"""The mechanism description of a serial chain: what a robot is, apart from how its
dynamics are computed (Pinocchio's ``Model``, ADAM's factories).

A ``Robot`` is a fixed base and a chain of movable joints, base to tip. Joint i carries
body i: its frame is the parent's frame moved by the joint's fixed ``origin`` (xyz, then
roll-pitch-yaw, as URDF writes it) and then turned by q_i about the unit ``axis`` (in the
joint's frame). Each body has a mass m, a centre of mass c and an inertia tensor I about
c, both in the body's frame; bodies fixed to a movable one are merged into it exactly
(``Body.merged``). ``frames`` name the frames one can ask the position of (every link of a
URDF, fixed ones included): the body they ride on and their pose in its frame. Gravity is
a vector in the base frame (default (0, 0, −9.81) m/s²).

Each movable joint has a ``Drive`` (the elastic transmission and its motor, the elements
of the planar arms: Spong's stiffness, the rotor's own inertia J_m and gear ratio N,
joint damping, link and motor friction, a torque limit); a rigid model needs none.

Examples
--------
>>> b = Body("link", 2.0, (0.0, 0.0, 0.5), np.diag([0.1, 0.1, 0.01]))
>>> m = b.merged(Body("tool", 1.0, (0.0, 0.0, 0.0), np.eye(3) * 1e-3),
...              transform(np.array([0.0, 0.0, 1.0]), np.zeros(3)))
>>> round(m.mass, 3), [round(float(v), 4) for v in m.com]
(3.0, [0.0, 0.0, 0.6667])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .choices import Range, vector
from .params import Friction

__all__ = ["Body", "Joint3D", "Drive", "Frame", "Robot", "transform", "rpy_matrix", "robot_from_arm",
           "DEFAULT_GRAVITY"]

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
_MASS = Range(0, 1e6, low_open=True, unit="kg")
_LENGTH = Range(-1e3, 1e3, unit="m")


def rpy_matrix(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): URDF's fixed-axis roll-pitch-yaw."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def transform(xyz, rpy) -> np.ndarray:
    """The 4×4 homogeneous transform of a URDF origin."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rpy)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def _check_inertia(owner: str, inertia: np.ndarray) -> np.ndarray:
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        raise ValueError(f"{owner}: inertia must be a finite 3x3 matrix; got shape "
                         f"{inertia.shape}")
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, abs(inertia).max())):
        raise ValueError(f"{owner}: the inertia tensor is not symmetric")
    eig = np.linalg.eigvalsh(inertia)
    scale = max(1e-300, float(eig.max()))
    if eig.min() < -1e-12 * scale:
        raise ValueError(f"{owner}: the inertia tensor is not positive semi-definite "
                         f"(principal moments {np.round(eig, 12).tolist()} kg·m²)")
    e = np.sort(eig)
    if e[0] + e[1] < e[2] * (1 - 1e-9) - 1e-12 * scale:
        raise ValueError(f"{owner}: the principal moments {np.round(e, 9).tolist()} kg·m² "
                         "break the triangle inequality (I1 + I2 >= I3): no rigid body has "
                         "them")
    return (inertia + inertia.T) / 2


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid body: ``mass`` [kg], ``com`` [m] and ``inertia`` [kg·m², about the com],
    both in the body's frame."""

    name: str
    mass: float
    com: tuple
    inertia: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _MASS.check(f"Body {self.name!r}", "mass", self.mass))
        object.__setattr__(self, "com", tuple(float(v) for v in
                                              vector(self.com, 3, f"Body {self.name!r}: com")))
        object.__setattr__(self, "inertia", _check_inertia(f"Body {self.name!r}",
                                                           self.inertia))

    def merged(self, other: "Body", T: np.ndarray) -> "Body":
        """This body and ``other``, whose frame is at ``T`` (4×4) in this one's: one body
        with the total mass, the combined centre of mass and the inertia about it
        (rotated, then moved by the parallel-axis theorem)."""
        R, p = T[:3, :3], T[:3, 3]
        c1, c2 = np.array(self.com), R @ np.array(other.com) + p
        m = self.mass + other.mass
        c = (self.mass * c1 + other.mass * c2) / m

        def shifted(inertia, mass, at):
            d = at - c
            return inertia + mass * (d @ d * np.eye(3) - np.outer(d, d))
        inertia = shifted(self.inertia, self.mass, c1) + \
            shifted(R @ other.inertia @ R.T, other.mass, c2)
        return Body(self.name, m, tuple(c), inertia)

    @property
    def standard_parameters(self) -> np.ndarray:
        """[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] with the inertia
        about the body frame's origin (Pinocchio's ``Inertia.toDynamicParameters`` order)."""
        c = np.array(self.com)
        J = self.inertia + self.mass * (c @ c * np.eye(3) - np.outer(c, c))
        return np.array([self.mass, *(self.mass * c), J[0, 0], J[0, 1], J[1, 1], J[0, 2],
                         J[1, 2], J[2, 2]])


@dataclass(frozen=True)
class Drive:
    """The drive of one joint (the planar arms' elements): Spong's ``stiffness`` k
    [N·m/rad], the rotor's own inertia J_m [kg·m², rotor side; felt as N² J_m] and gear
    ratio N, the damping on the torsion rate [N·m·s/rad], link and motor friction (eq. 14)
    and the torque limit [N·m, link side]. The nonlinear joint (eqs. 12, 13, 18) adds the
    cubic ``a1`` [N·m/rad³] and the soft windup ``k_sw`` [N·m/rad], ``a_sw`` [1/rad²] to
    the linear term a2 = ``stiffness``.

    Parameters
    ----------
    stiffness : float
        k [N·m/rad], > 0.
    rotor_inertia : float
        J_m [kg·m²], the rotor's own, > 0.
    gear_ratio : float, optional
        N (default 1).
    damping : float, optional
        On the torsion rate [N·m·s/rad] (default 0).
    friction, motor_friction : Friction, optional
        On the link's rate and the rotor's (default none).
    torque_limit : float, optional
        [N·m] link side (default inf).
    a1, k_sw, a_sw : float, optional
        The nonlinear joint's cubic and soft-windup terms (default 0).
    """

    stiffness: float
    rotor_inertia: float
    gear_ratio: float = 1.0
    damping: float = 0.0
    friction: Friction = field(default_factory=Friction.off)
    motor_friction: Friction = field(default_factory=Friction.off)
    torque_limit: float = math.inf
    a1: float = 0.0
    k_sw: float = 0.0
    a_sw: float = 1.0

    def __post_init__(self) -> None:
        from .params import Joint, Rotor
        Joint(self.stiffness, self.a1, self.stiffness, self.k_sw, self.a_sw,
              self.damping)                                  # the planar arms' ranges
        Rotor(self.rotor_inertia, self.gear_ratio, self.torque_limit)
        for name in ("friction", "motor_friction"):
            if not isinstance(getattr(self, name), Friction):
                raise ValueError(f"Drive.{name}: expected Friction, got "
                                 f"{type(getattr(self, name)).__name__}")


@dataclass(frozen=True, eq=False)
class Joint3D:
    """A movable joint: its ``origin`` (4×4, in the parent's frame) and unit ``axis`` (in
    its own frame); ``kind`` revolute or continuous (both turn; continuous has no limits)."""

    name: str
    origin: np.ndarray
    axis: tuple
    kind: str = "revolute"

    def __post_init__(self) -> None:
        a = vector(self.axis, 3, f"joint {self.name!r}: axis")
        norm = float(np.linalg.norm(a))
        if norm < 1e-9:
            raise ValueError(f"joint {self.name!r}: axis {a.tolist()} is zero; give a "
                             "direction")
        object.__setattr__(self, "axis", tuple(a / norm))
        T = np.asarray(self.origin, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError(f"joint {self.name!r}: origin must be a finite 4x4 transform")
        object.__setattr__(self, "origin", T)
        if self.kind not in ("revolute", "continuous"):
            raise ValueError(f"joint {self.name!r}: type {self.kind!r}; allowed revolute, "
                             "continuous (lock prismatic joints, or leave them out)")


@dataclass(frozen=True, eq=False)
class Frame:
    """A named frame: the body it rides on (-1: the base) and its pose (4×4) in it."""

    name: str
    body: int
    pose: np.ndarray


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial chain (``module docstring``): ``joints[i]`` carries ``bodies[i]``; the
    base's own bodies do not move and are left out. ``load_robot`` builds one from a URDF.

    Parameters
    ----------
    name : str
        The robot's name.
    joints, bodies : tuple
        The movable joints and the bodies they carry, base to tip.
    frames : tuple, optional
        Named frames (the URDF's links).
    gravity : tuple of float, optional
        [m/s²] in the base frame (default (0, 0, −9.81)).
    drives : tuple of Drive, optional
        One per joint (the elastic models need them).
    task_frame : str, optional
        The frame the task space is (default the last body's).
    source : str, optional
        Where it came from (the URDF's path).
    """

    name: str
    joints: tuple
    bodies: tuple
    frames: tuple = ()
    gravity: tuple = DEFAULT_GRAVITY
    drives: tuple | None = None
    #: the frame whose origin the task space is (default: the last body's)
    task_frame: str | None = None
    source: str = ""

    def __post_init__(self) -> None:
        if not self.joints or len(self.joints) != len(self.bodies):
            raise ValueError(f"robot {self.name!r}: {len(self.joints)} movable joints and "
                             f"{len(self.bodies)} bodies; one body per joint, at least one")
        object.__setattr__(self, "gravity", tuple(vector(self.gravity, 3, "robot gravity")))
        if np.linalg.norm(self.gravity) > 100:
            raise ValueError(f"robot gravity {list(self.gravity)} m/s²: allowed |g| <= 100")
        if self.drives is not None:
            if len(self.drives) != len(self.joints) or not all(
                    isinstance(d, Drive) for d in self.drives):
                raise ValueError(f"robot {self.name!r}: one Drive per movable joint "
                                 f"({len(self.joints)}); got {len(self.drives)}")
        names = [f.name for f in self.frames]
        if self.task_frame is not None and self.task_frame not in names:
            raise ValueError(f"task frame {self.task_frame!r}: not a frame of the robot; it "
                             f"has {', '.join(names)}")

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The movable joints, base to tip (the order of q)."""
        return tuple(j.name for j in self.joints)

    def frame(self, name: str) -> Frame:
        """The frame named ``name``.

        Parameters
        ----------
        name : str
            A frame of the robot.

        Returns
        -------
        Frame

        Raises
        ------
        ValueError
            Naming the frames the robot has.
        """
        for f in self.frames:
            if f.name == name:
                return f
        raise ValueError(f"frame {name!r}: the robot has {', '.join(f.name for f in self.frames)}")

    def with_drives(self, drives) -> "Robot":
        """The robot with these drives.

        Parameters
        ----------
        drives : sequence of Drive
            One per joint.

        Returns
        -------
        Robot
        """
        import dataclasses
        return dataclasses.replace(self, drives=tuple(drives))


def robot_from_arm(params, name: str = "planar arm") -> Robot:
    """A planar arm (``ArmParameters``) as a ``Robot``: link i along the x axis of its
    frame (the next joint at (l_i, 0, 0), the centre of mass at (l_ci, 0, 0), inertia I_i
    about z, the plane's normal), every joint about z, gravity along −y of the base, the
    drives from its rotors, joints and frictions (the spatial derivation of it is the
    planar model: a test holds them equal)."""
    from .params import ArmParameters, FrictionScope
    if not isinstance(params, ArmParameters):
        raise ValueError(f"params must be ArmParameters; got {type(params).__name__}")
    joints, bodies, frames = [], [], [Frame("base", -1, np.eye(4))]
    for i, link in enumerate(params.links):
        origin = transform((params.links[i - 1].length, 0.0, 0.0) if i else (0, 0, 0),
                           (0, 0, 0))
        joints.append(Joint3D(f"joint{i + 1}", origin, (0.0, 0.0, 1.0)))
        bodies.append(Body(f"link{i + 1}", link.mass, (link.com, 0.0, 0.0),
                           np.diag([0.0, link.inertia, link.inertia])))
        frames.append(Frame(f"link{i + 1}", i, np.eye(4)))
    frames.append(Frame("tip", len(bodies) - 1,
                        transform((params.links[-1].length, 0, 0), (0, 0, 0))))
    scope = params.friction_scope is FrictionScope.ALL
    drives = tuple(Drive(j.stiffness, r.inertia, r.gear_ratio, j.damping,
                         f if scope else Friction.off(), mf, r.torque_limit, j.a1, j.k_sw,
                         j.a_sw)
                   for j, r, f, mf in zip(params.joints, params.rotors, params.friction,
                                          params.motor_friction))
    return Robot(name, tuple(joints), tuple(bodies), tuple(frames),
                 (0.0, -params.gravity, 0.0), drives, "tip")
