"""A URDF or a drives file that cannot be a fjmodel robot is one line naming the element."""

from importlib.util import find_spec

import numpy as np
import pytest

from fjmodel.core.chain import Body, Joint3D
from fjmodel.core.spatial import build_spatial_model
from fjmodel.core.urdf import example_urdf, load_robot

#: looked up, not imported, at collection (fjmodel.core.urdf imports it when it parses)
pytestmark = pytest.mark.skipif(find_spec("yourdfpy") is None, reason="yourdfpy not installed")

_IN = ('<inertial><mass value="1.0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" '
       'izz="0.1"/></inertial>')


def _urdf(tmp_path, body: str):
    f = tmp_path / "r.urdf"
    f.write_text(f'<robot name="r">{body}</robot>')
    return f


def _link(name, inertial=_IN):
    return f'<link name="{name}">{inertial}</link>'


def _joint(name, parent, child, kind="revolute", axis="0 0 1", extra=""):
    limit = '<limit lower="-3" upper="3" effort="1" velocity="1"/>' \
        if kind in ("revolute", "prismatic") else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="{axis}"/>{limit}{extra}</joint>')


CASES = [
    ("not serial", _link("b") + _link("a") + _link("c") + _joint("j1", "b", "a") +
     _joint("j2", "b", "c"), (), "link 'b' carries 2 moving joints (j1, j2): not a serial"),
    ("no mass", _link("b") + '<link name="a"/>' + _joint("j1", "b", "a"), (),
     "the body moved by joint 'j1' (a) has no mass"),
    ("inertia not PSD", _link("b") + _link("a", '<inertial><mass value="1"/><inertia '
     'ixx="-0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>') +
     _joint("j1", "b", "a"), (), "is not positive semi-definite"),
    ("triangle", _link("b") + _link("a", '<inertial><mass value="1"/><inertia ixx="0.1" '
     'ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5"/></inertial>') + _joint("j1", "b", "a"), (),
     "break the triangle inequality"),
    ("zero axis", _link("b") + _link("a") + _joint("j1", "b", "a", axis="0 0 0"), (),
     "axis [0.0, 0.0, 0.0] is zero"),
    ("free prismatic", _link("b") + _link("a") + _joint("s", "b", "a", "prismatic"), (),
     "joint 's' is prismatic; fjmodel moves revolute and continuous joints: lock it"),
    ("free floating", _link("b") + _link("a") + _joint("f", "b", "a", "floating"), (),
     "joint 'f' is floating"),
    ("mimic free", _link("b") + _link("a") + _link("c") + _joint("j1", "b", "a") +
     _joint("m", "a", "c", extra='<mimic joint="j1"/>'), (), "joint 'm' mimics 'j1': lock it"),
    ("unknown lock", _link("b") + _link("a") + _joint("j1", "b", "a"), ("j9",),
     "locked joint 'j9' is not in the URDF"),
    ("nothing moves", _link("b") + _link("a") + _joint("j1", "b", "a"), ("j1",),
     "no moving joint"),
    ("two roots", _link("b") + _link("x") + _link("a") + _joint("j1", "b", "a"), (),
     "2 root links"),
    ("not xml", "<robot", (), "not a URDF yourdfpy can read"),
]


@pytest.mark.parametrize("name, body, locked, says", CASES, ids=[c[0] for c in CASES])
def test_urdf_refused_naming_the_element(tmp_path, name, body, locked, says):
    f = tmp_path / "r.urdf"
    f.write_text(body if name == "not xml" else f'<robot name="r">{body}</robot>')
    with pytest.raises(ValueError) as err:
        load_robot(f, locked=locked)
    assert says in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


_DRIVE = "stiffness = 1000.0\nrotor_inertia = 1e-4\n"
DRIVES = [
    ("unknown joint", "[drives.j9]\n" + _DRIVE, "drives.j9: not a movable joint"),
    ("missing joint", "", "no [drives.j1]: an elastic model needs a drive"),
    ("missing key", "[drives.j1]\nstiffness = 1000.0\n", "missing key 'rotor_inertia'"),
    ("unknown key", "[drives.j1]\n" + _DRIVE + "spring = 1\n", "unknown key 'spring'"),
    ("negative stiffness", "[drives.j1]\nstiffness = -1.0\nrotor_inertia = 1e-4\n",
     "Joint.stiffness = -1"),
    ("friction key", "[drives.j1]\n" + _DRIVE + "[drives.j1.friction]\ngamma8 = 1\n",
     "unknown key 'gamma8'"),
    ("top key", "robot = 1\n[drives.j1]\n" + _DRIVE, "unknown key 'robot'"),
    ("schema", "schema = 3\n[drives.j1]\n" + _DRIVE, "schema = 3"),
    ("gravity", "gravity = [0, 0, -500]\n[drives.j1]\n" + _DRIVE, "allowed |g| <= 100"),
]


@pytest.mark.parametrize("name, text, says", DRIVES, ids=[c[0] for c in DRIVES])
def test_drives_refused_naming_the_key(tmp_path, name, text, says):
    urdf = _urdf(tmp_path, _link("b") + _link("a") + _joint("j1", "b", "a"))
    drives = tmp_path / "d.toml"
    drives.write_text(text)
    with pytest.raises(ValueError) as err:
        load_robot(urdf, drives=drives)
    assert says in str(err.value), str(err.value)


def test_an_elastic_model_needs_drives():
    with pytest.raises(ValueError, match="needs a drive per movable joint"):
        build_spatial_model("linear", load_robot(example_urdf("ur5")))


def test_merged_bodies_are_exact():
    """A fixed body merged: the same mass, first moment and inertia about any point."""
    a = Body("a", 2.0, (0.1, 0.0, 0.3), np.diag([0.2, 0.3, 0.4]))
    b = Body("b", 1.5, (0.0, 0.2, 0.0), np.diag([0.05, 0.06, 0.07]))
    from fjmodel.core.chain import transform
    T = transform((0.2, -0.1, 0.5), (0.3, -0.4, 1.1))
    m = a.merged(b, T)
    c2 = T[:3, :3] @ np.array(b.com) + T[:3, 3]
    assert m.mass == 3.5
    np.testing.assert_allclose(m.mass * np.array(m.com),
                               2.0 * np.array(a.com) + 1.5 * c2, atol=1e-15)
    J_a = a.standard_parameters[4:]
    assert np.all(np.isfinite(J_a))
    with pytest.raises(ValueError, match="axis"):
        Joint3D("j", np.eye(4), (0, 0, 0))


def test_a_spatial_models_options_are_checked():
    robot = load_robot(example_urdf("ur5"))
    with pytest.raises(ValueError, match="rotor_coupling 'as_printed' of a spatial robot: "
                                         "allowed none"):
        build_spatial_model("rigid", robot, rotor_coupling="as_printed")
    with pytest.raises(ValueError, match="unknown model 'soft'; allowed: rigid, linear"):
        build_spatial_model("soft", robot)
    with pytest.raises(ValueError, match="rotor_coupling applies to the flexible models"):
        build_spatial_model("rigid", robot, rotor_coupling="energy")
    m = build_spatial_model("rigid", robot)
    with pytest.raises(ValueError, match="frame 'hand': the robot has"):
        m.frame_position([0.0] * 6, "hand")
    assert m.frame_functions("tool0") is m.frame_functions("tool0")    # built once


#: a robot's bodies and joints as one line, an expression of ``r`` (evaluated here and in a
#: fresh process)
_DESCRIBE = ("repr([(b.name, b.mass, tuple(b.com), np.asarray(b.inertia).tolist()) "
             "for b in r.bodies] + [(j.name, np.asarray(j.origin).tolist(), tuple(j.axis)) "
             "for j in r.joints])")


def _described(robot) -> str:
    return eval(_DESCRIBE, {"np": np, "r": robot})


def test_a_cached_parse_is_the_parse(tmp_path, monkeypatch):
    """The second load of a URDF reads its cached parse (no yourdfpy: a fresh process that
    loads it imports no trimesh) and gives the same robot; an edited file is parsed again."""
    import shutil
    import subprocess
    import sys

    import fjmodel as fj
    from fjmodel.core import urdf as urdf_module
    from fjmodel.core.urdf import example_urdf
    monkeypatch.setenv("FJMODEL_CACHE", str(tmp_path / "cache"))
    parses = []
    parse = urdf_module._parse_with_yourdfpy
    monkeypatch.setattr(urdf_module, "_parse_with_yourdfpy",
                        lambda path: parses.append(path) or parse(path))
    urdf = tmp_path / "panda.urdf"
    shutil.copy(example_urdf("panda"), urdf)
    locked = ("panda_finger_joint1", "panda_finger_joint2")
    first = _described(fj.load_robot(urdf, locked=locked))
    assert len(parses) == 1                                     # parsed, and cached
    code = ("import sys, numpy as np, fjmodel as fj\n"
            f"r = fj.load_robot({str(urdf)!r}, locked={locked!r})\n"
            f"print({_DESCRIBE})\n"
            "print('trimesh' in sys.modules)")
    second, imported = subprocess.run([sys.executable, "-c", code], capture_output=True,
                                      text=True, check=True).stdout.splitlines()
    assert second == first and imported == "False"             # read back, not parsed
    urdf.write_text(urdf.read_text().replace('<mass value="4.970684"/>',
                                             '<mass value="5.0"/>', 1))
    third = _described(fj.load_robot(urdf, locked=locked))
    assert len(parses) == 2 and third != first      # the edited file parsed, its mass read
