"""A robot from its URDF (``load_robot``), read by yourdfpy (a maintained URDF library: no
XML is parsed here), and its drives from a TOML file (``load_drives``).

The URDF becomes a ``chain.Robot``: revolute and continuous joints move; fixed joints, and
the joints named in ``locked`` (a gripper's fingers, a mimic joint, a prismatic joint)
held at zero, merge their child link into the body they ride on (mass, centre of mass and
inertia transformed exactly); every link stays a named frame. What the chain cannot be is
refused naming the element: a tree that is not a serial chain once the locked joints are
fixed, a moving body without mass, a prismatic or floating joint left free, an inertia
tensor that no rigid body has, a zero axis.

The drives file (TOML, schema 1)::

    schema = 1
    gravity = [0.0, 0.0, -9.81]      # m/s², base frame (optional)
    [drives.panda_joint1]            # one table per movable joint, by its URDF name
    stiffness = 5000.0               # N·m/rad                           required
    rotor_inertia = 4.0e-5           # kg·m², the rotor's own             required
    gear_ratio = 100.0               # default 1
    damping = 5.0                    # N·m·s/rad on the torsion rate     default 0
    torque_limit = 87.0              # N·m at the joint                  default inf
    a1 = 0.0                         # the nonlinear joint (eq. 18): cubic, N·m/rad³
    k_sw = 0.0                       # soft windup (eq. 13), N·m/rad; a_sw 1/rad²
    [drives.panda_joint1.friction]   # eq. (14) on the link rate; and .motor_friction
    gamma4 = 1.0

Examples
--------
>>> robot = load_robot(example_urdf("ur5"))
>>> robot.n_joints, robot.joint_names[:2]
(6, ('shoulder_pan_joint', 'shoulder_lift_joint'))
"""

from __future__ import annotations

import math
from importlib import metadata
from pathlib import Path

import numpy as np

from ..files import input_path, read_toml
from ..schema import Reader
from .chain import DEFAULT_GRAVITY, Body, Drive, Frame, Joint3D, Robot
from .params import Friction

__all__ = ["load_robot", "load_drives", "drives_from_dict", "example_urdf", "EXAMPLE_URDFS"]

#: URDFs of ``example-robot-data`` by short name (its package's own paths)
EXAMPLE_URDFS = {"panda": "panda_description/urdf/panda.urdf",
                 "ur5": "ur_description/urdf/ur5_robot.urdf",
                 "ur3": "ur_description/urdf/ur3_robot.urdf",
                 "kinova": "kinova_description/robots/kinova.urdf",
                 "z1": "z1_description/urdf/z1.urdf",
                 "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf"}


def example_urdf(name: str) -> Path:
    """The path of an ``example-robot-data`` URDF (``pip install example-robot-data``)."""
    if name not in EXAMPLE_URDFS:
        raise ValueError(f"example URDF {name!r}: allowed {', '.join(EXAMPLE_URDFS)}")
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        raise ImportError("example URDFs need example-robot-data: pip install "
                          "example-robot-data") from None
    base = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    path = base / EXAMPLE_URDFS[name]
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not in this example-robot-data")
    return path


#: bump when ``_plain``'s structure changes (cached parses are keyed by it)
_PARSE_VERSION = 1


def _parse(path: Path):
    """The URDF's joints and links as plain namespaces (what ``load_robot`` reads of
    them: names, parents, types, origins, axes, mimics, inertials), parsed by yourdfpy.

    A parse is cached on disk (``files.cache_root()`` / urdf, as JSON, keyed by the file's
    bytes, yourdfpy's version and ``_PARSE_VERSION``): yourdfpy imports trimesh and scipy
    (about a second of every process that reads a URDF, by `python -X importtime`); a
    cached parse takes milliseconds."""
    import hashlib
    import json
    from types import SimpleNamespace
    try:
        version = metadata.version("yourdfpy")
    except metadata.PackageNotFoundError:
        raise ImportError("URDF import needs yourdfpy: pip install 'fjmodel[urdf]'") from None
    key = hashlib.sha256(path.read_bytes() + f"\n{version}\n{_PARSE_VERSION}".encode()
                         ).hexdigest()[:32]
    from ..files import cache_root, write_text
    cached = cache_root() / "urdf" / f"{key}.json"
    try:
        plain = json.loads(cached.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        plain = _plain(_parse_with_yourdfpy(path))
        try:
            cached.parent.mkdir(parents=True, exist_ok=True)
            write_text(cached, json.dumps(plain))
        except OSError:
            pass                          # an unwritable cache costs time, never a result

    def ns(d):
        return None if d is None else SimpleNamespace(**d)
    joints = [SimpleNamespace(**{**j, "mimic": ns(j["mimic"])}) for j in plain["joints"]]
    links = [SimpleNamespace(name=lk["name"], inertial=ns(lk["inertial"]))
             for lk in plain["links"]]
    return SimpleNamespace(joints=joints, links=links)


def _parse_with_yourdfpy(path: Path):
    try:
        import yourdfpy
    except ImportError:
        raise ImportError("URDF import needs yourdfpy: pip install 'fjmodel[urdf]'") from None
    try:
        urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False,
                                  load_collision_meshes=False)
    except Exception as err:                        # the parser's own words, one line
        raise ValueError(f"{path}: not a URDF yourdfpy can read "
                         f"({type(err).__name__}: {str(err).splitlines()[0][:200]})") from None
    return urdf.robot


def _matrix(v):
    return None if v is None else np.asarray(v, dtype=float).tolist()


def _plain(robot) -> dict:
    """yourdfpy's robot as JSON-ready dicts (only what ``load_robot`` reads)."""
    def inertial(i):
        if i is None:
            return None
        return {"mass": None if i.mass is None else float(i.mass),
                "origin": _matrix(i.origin), "inertia": _matrix(i.inertia)}
    return {"joints": [{"name": j.name, "parent": j.parent, "child": j.child, "type": j.type,
                        "origin": _matrix(j.origin), "axis": _matrix(j.axis),
                        "mimic": None if j.mimic is None else {"joint": j.mimic.joint}}
                       for j in robot.joints],
            "links": [{"name": lk.name, "inertial": inertial(lk.inertial)}
                      for lk in robot.links]}


class _Mass:
    """Mass, first moment and inertia about the body origin, accumulated."""

    def __init__(self) -> None:
        self.m, self.h, self.J = 0.0, np.zeros(3), np.zeros((3, 3))

    def add(self, inertial, T: np.ndarray, where: str) -> None:
        if inertial is None or inertial.mass is None or inertial.mass == 0:
            return
        m = float(inertial.mass)
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"{where}: mass {m} kg; allowed > 0")
        origin = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, float)
        I_c = np.asarray(inertial.inertia, dtype=float)
        Body(where, m, (0, 0, 0), I_c)                 # the tensor checked as a body's
        P = T @ origin
        R, c = P[:3, :3], P[:3, 3]
        I_body = R @ I_c @ R.T
        self.m += m
        self.h += m * c
        self.J += I_body + m * (c @ c * np.eye(3) - np.outer(c, c))

    def body(self, name: str, joint: str) -> Body:
        if self.m <= 0:
            raise ValueError(f"the body moved by joint {joint!r} ({name}) has no mass: give "
                             "its link an <inertial>")
        c = self.h / self.m
        I_c = self.J - self.m * (c @ c * np.eye(3) - np.outer(c, c))
        return Body(name, self.m, tuple(c), I_c)


#: the robots this process has loaded, by their files' contents and options (a Robot is
#: immutable: the same one serves every caller, and its derived models are cached with it)
_LOADED: dict = {}


def load_robot(urdf, drives=None, locked=(), gravity=None, task_frame: str | None = None
               ) -> Robot:
    """The ``Robot`` of a URDF file (module docstring).

    Parameters
    ----------
    urdf : str or Path
        The URDF file.
    drives : str, Path, dict or None
        A drives file (TOML), or its parsed mapping; None: no drives (a rigid model).
    locked : sequence of str
        Joints held at zero and merged (a gripper's fingers).
    gravity : 3 numbers, optional
        m/s² in the base frame (default: the drives file's, else (0, 0, −9.81)).
    task_frame : str, optional
        The frame whose origin is the task space (default: the last frame of the last
        moving body not carried by a locked joint: a gripper's locked fingers are not it).

    The same files (by their contents) with the same options give the same ``Robot``
    object in one process, so a model derived from it once (``build_model``) is not
    derived again.
    """
    path = input_path(urdf, "load_robot")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such URDF file")
    key = _load_key(path, drives, locked, gravity, task_frame)
    if key is not None and key in _LOADED:
        return _LOADED[key]
    robot = _load_robot(path, drives, locked, gravity, task_frame)
    if key is not None:
        if len(_LOADED) >= 16:
            _LOADED.pop(next(iter(_LOADED)))
        _LOADED[key] = robot
    return robot


def _load_key(path: Path, drives, locked, gravity, task_frame):
    """What a loaded robot depends on, or None (drives given as a mapping: not cached)."""
    import hashlib
    if isinstance(drives, dict):
        return None
    try:
        d = None if drives is None else (str(Path(drives).resolve()), hashlib.sha256(
            Path(drives).read_bytes()).hexdigest())
        return (str(path.resolve()), hashlib.sha256(path.read_bytes()).hexdigest(), d,
                tuple(locked), None if gravity is None else tuple(float(g) for g in gravity),
                task_frame)
    except (OSError, TypeError, ValueError):
        return None                      # the loader says what is wrong


def _load_robot(path: Path, drives, locked, gravity, task_frame) -> Robot:
    model = _parse(path)
    joints = {j.name: j for j in model.joints}
    locked = tuple(locked)
    unknown = [n for n in locked if n not in joints]
    if unknown:
        raise ValueError(f"{path}: locked joint {unknown[0]!r} is not in the URDF; it has "
                         f"{', '.join(joints)}")
    links = {lk.name: lk for lk in model.links}
    children: dict[str, list] = {}
    for j in model.joints:
        children.setdefault(j.parent, []).append(j)
    roots = [n for n in links if n not in {j.child for j in model.joints}]
    if len(roots) != 1:
        raise ValueError(f"{path}: {len(roots)} root links ({', '.join(roots)}); a robot has "
                         "one base")
    moving, frames, bodies = [], [], []
    masses: list[_Mass] = []

    gripper: set[str] = set()                  # frames carried by a locked joint

    def visit(link_name: str, body: int, T: np.ndarray, held: bool = False) -> None:
        frames.append(Frame(link_name, body, T.copy()))
        if held:
            gripper.add(link_name)
        if body >= 0:
            masses[body].add(links[link_name].inertial, T, f"{path}: link {link_name!r}")
        free = []
        for j in children.get(link_name, []):
            origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
            if j.type == "fixed" or j.name in locked:
                visit(j.child, body, T @ origin, held or j.name in locked)
                continue
            if j.mimic is not None:
                raise ValueError(f"{path}: joint {j.name!r} mimics {j.mimic.joint!r}: lock it "
                                 f"(locked=({j.name!r}, ...), --lock {j.name})")
            if j.type not in ("revolute", "continuous"):
                raise ValueError(f"{path}: joint {j.name!r} is {j.type}; fjmodel moves "
                                 "revolute and continuous joints: lock it (locked=..., "
                                 "--lock NAME)")
            free.append((j, origin))
        if len(free) > 1:
            raise ValueError(f"{path}: link {link_name!r} carries {len(free)} moving joints "
                             f"({', '.join(j.name for j, _ in free)}): not a serial chain; "
                             "lock all but one branch")
        for j, origin in free:
            moving.append(Joint3D(j.name, T @ origin, tuple(j.axis if j.axis is not None
                                                            else (1.0, 0.0, 0.0)), j.type))
            masses.append(_Mass())
            visit(j.child, len(moving) - 1, np.eye(4))

    visit(roots[0], -1, np.eye(4))
    if not moving:
        raise ValueError(f"{path}: no moving joint once {', '.join(locked) or 'nothing'} is "
                         "locked")
    for i, j in enumerate(moving):
        child = next(f.name for f in frames if f.body == i)
        bodies.append(masses[i].body(child, j.name))
    spec = _drives_mapping(drives)
    robot_gravity = gravity if gravity is not None else spec.get("gravity", DEFAULT_GRAVITY)
    drive_list = drives_from_dict(spec, [j.name for j in moving],
                                  str(drives) if drives is not None else "drives") \
        if drives is not None else None
    last = [f.name for f in frames if f.body == len(moving) - 1]
    task = task_frame or next((f for f in reversed(last) if f not in gripper), last[-1])
    return Robot(Path(path).stem, tuple(moving), tuple(bodies), tuple(frames),
                 tuple(robot_gravity), drive_list, task, str(path))


def _drives_mapping(drives) -> dict:
    if drives is None:
        return {}
    if isinstance(drives, dict):
        return drives
    return read_toml(input_path(drives, "drives"))


_DRIVE_KEYS = {"stiffness", "rotor_inertia", "gear_ratio", "damping", "torque_limit",
               "friction", "motor_friction", "a1", "k_sw", "a_sw"}


def _friction(r: Reader, where: str, table) -> Friction:
    if not isinstance(table, dict):
        raise r.fail(where, "expected a table of gamma1 ... gamma6")
    keys = [f"gamma{i}" for i in range(1, 7)]
    r.keys(where, table, keys)
    return r.build(where, Friction, **{k: r.numeric(where, k, table.get(k, 0.0)) for k in keys})


def drives_from_dict(data: dict, joint_names, source: str = "drives") -> tuple:
    """One ``Drive`` per movable joint from a drives mapping (module docstring)."""
    r = Reader(source)
    r.table("", data)
    r.keys("", data, ("schema", "gravity", "drives", "name"))
    if data.get("schema", 1) != 1:
        raise r.fail("", f"schema = {data['schema']!r}; this fjmodel reads schema 1")
    tables = data.get("drives", {})
    if not isinstance(tables, dict):
        raise r.fail("drives", "[drives] must hold one table per joint")
    extra = [n for n in tables if n not in joint_names]
    if extra:
        raise r.fail(f"drives.{extra[0]}", "not a movable joint of the robot; they are "
                     f"{', '.join(joint_names)}")
    missing = [n for n in joint_names if n not in tables]
    if missing:
        raise r.fail("", f"no [drives.{missing[0]}]: an elastic model needs a drive for "
                     "every movable joint")
    out = []
    for name in joint_names:
        where = f"drives.{name}"
        t = r.table(where, tables[name])
        r.keys(where, t, _DRIVE_KEYS)
        r.required(where, t, ("stiffness", "rotor_inertia"),
                   lambda key: "N·m/rad" if key == "stiffness" else "kg·m²")
        out.append(r.build(where, Drive, stiffness=t["stiffness"],
                           rotor_inertia=t["rotor_inertia"],
                           gear_ratio=t.get("gear_ratio", 1.0), damping=t.get("damping", 0.0),
                           friction=_friction(r, f"{where}.friction", t.get("friction", {})),
                           motor_friction=_friction(r, f"{where}.motor_friction",
                                                    t.get("motor_friction", {})),
                           torque_limit=t.get("torque_limit", math.inf), a1=t.get("a1", 0.0),
                           k_sw=t.get("k_sw", 0.0), a_sw=t.get("a_sw", 1.0)))
    return tuple(out)


def load_drives(path, joint_names) -> tuple:
    """The drives of a TOML file for these joints."""
    path = input_path(path, "load_drives")
    return drives_from_dict(read_toml(path), list(joint_names), str(path))
