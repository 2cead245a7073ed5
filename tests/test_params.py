import math

import numpy as np
import pytest

from fjmodel import (ArmParameters, Friction, Joint, Link, ParameterLayout, Rotor, StateLayout,
                     build_model, paper_parameters)
from fjmodel.core.params import PAPER_FRICTION, PAPER_JOINT, PAPER_LINK, PAPER_ROTOR


def test_paper_values():
    p = paper_parameters()
    assert p.n_links == 2
    link = p.links[0]
    assert (link.length, link.mass) == (4.5, 1.5075)
    assert link.com == pytest.approx(2.25)
    assert link.inertia == pytest.approx(1.5075 * 4.5**2 / 12)
    assert p.rotors[1].inertia == 1.0
    assert (p.joints[0].stiffness, p.joints[0].a1, p.joints[0].a2) == (500, 500, 500)
    assert (p.joints[0].k_sw, p.joints[0].a_sw) == (10, 3000)
    assert p.friction[0].gammas == (0.5, 150, 50, 2, 100, 0.5)


def test_n_links_repeats_per_link_values():
    p = paper_parameters(n_links=5)
    assert p.n_links == 5
    assert set(p.links) == {PAPER_LINK} and set(p.joints) == {PAPER_JOINT}
    assert build_model("linear", n_links=5).params.n_links == 5


def test_pack_unpack_round_trip():
    p = paper_parameters(3).with_joints(stiffness=200)
    layout = ParameterLayout(3)
    v = p.pack()
    assert v.shape == (layout.size,) == (3 * 25 + 1,)     # 25 per link, then gravity
    assert layout.unpack(v, p.friction_scope) == p
    assert v[layout.index("k", 2)] == 200
    assert layout.names[:3] == ["l_1", "m_1", "lc_1"]
    assert len(set(layout.names)) == layout.size


def test_state_layout_order():
    s = StateLayout(2, flexible=True)
    assert s.names == ["q1", "q2", "dq1", "dq2", "qm1", "qm2", "dqm1", "dqm2"]
    x = s.compose([1, 2], [3, 4], [5, 6], [7, 8])
    assert list(x[s.q]) == [1, 2] and list(x[s.dqm]) == [7, 8]
    assert StateLayout(2, flexible=False).names == ["q1", "q2", "dq1", "dq2"]
    with pytest.raises(ValueError, match="rigid model has no qm"):
        StateLayout(2, flexible=False).qm


def _arm(**overrides):
    parts = dict(links=(PAPER_LINK,) * 2, rotors=(PAPER_ROTOR,) * 2, joints=(PAPER_JOINT,) * 2,
                 friction=(PAPER_FRICTION,) * 2)
    parts.update(overrides)
    return ArmParameters(**parts)


BAD = [
    ("negative length", lambda: Link(-1.0, 1.0, 0.5, 0.1), "Link.length", "(0, 1000] m"),
    ("zero mass", lambda: Link(1.0, 0.0, 0.5, 0.1), "Link.mass", "(0, 1e+06] kg"),
    ("negative mass", lambda: Link(1.0, -1.5, 0.5, 0.1), "Link.mass", "(0, 1e+06] kg"),
    ("NaN mass", lambda: Link(1.0, math.nan, 0.5, 0.1), "Link.mass", "not finite"),
    ("infinite length", lambda: Link(math.inf, 1.0, 0.5, 0.1), "Link.length", "not finite"),
    ("com past the tip", lambda: Link(1.0, 1.0, 1.5, 0.1), "Link.com", "<= Link.length = 1 (the centre of mass lies on its link)"),
    ("zero inertia", lambda: Link(1.0, 1.0, 0.5, 0.0), "Link.inertia", "(0, 1e+09]"),
    ("zero rotor inertia", lambda: Rotor(0.0), "Rotor.inertia", "(0, 1e+09]"),
    ("zero stiffness", lambda: Joint(0.0, 1, 1, 0, 1), "Joint.stiffness", "(0, 1e+09]"),
    ("negative stiffness", lambda: Joint(-5.0, 1, 1, 0, 1), "Joint.stiffness", "(0, 1e+09]"),
    ("negative a1", lambda: Joint(1, -1, 1, 0, 1), "Joint.a1", "[0, 1e+09]"),
    ("zero a2", lambda: Joint(1, 1, 0, 0, 1), "Joint.a2", "(0, 1e+09]"),
    ("zero a_sw", lambda: Joint(1, 1, 1, 0, 0.0), "Joint.a_sw", "(0, 1e+09]"),
    ("negative a_sw", lambda: Joint(1, 1, 1, 0, -3000), "Joint.a_sw", "(0, 1e+09]"),
    ("negative k_sw", lambda: Joint(1, 1, 1, -1, 1), "Joint.k_sw", "[0, 1e+09]"),
    ("k_sw above a2", lambda: Joint(1, 1, 1, 2, 1), "Joint.k_sw", "< Joint.a2 = 1"),
    ("k_sw equal to a2", lambda: Joint(1, 1, 1, 1, 1), "Joint.k_sw",
     "< Joint.a2 = 1 (the joint stays stiff at zero torsion"),
    ("negative friction", lambda: Friction(-0.5, 150, 50, 2, 100, 0.5), "Friction.gamma1",
     "[0, 1e+06]"),
    ("anti-Stribeck friction", lambda: Friction(0.5, 10, 50, 2, 100, 0.5), "Friction.gamma3",
     "<= Friction.gamma2 = 10 (gamma2 >= gamma3 so that friction dissipates)"),
    ("not a number", lambda: Rotor("heavy"), "Rotor.inertia", "not a number"),
    ("wrong number of joints", lambda: _arm(joints=(PAPER_JOINT,) * 3), "ArmParameters.joints",
     "must equal the number of links (2)"),
    ("no links", lambda: _arm(links=(), rotors=(), joints=(), friction=()),
     "ArmParameters.links", "[1, inf)"),
    ("zero links", lambda: paper_parameters(n_links=0), "n_links", "[1, inf)"),
    ("absurd rod", lambda: Link.uniform_rod(1e150, 1.0), "Link.length", "(0, 1000] m"),
    ("bool length", lambda: Link(True, 1.0, 0.5, 0.1), "Link.length", "not a number"),
    ("wrong p length", lambda: ParameterLayout(2).unpack(np.ones(5)), "parameter vector",
     "expected 51"),
    ("unknown model", lambda: build_model("elastic"), "unknown model 'elastic'",
     "allowed: rigid, linear, nonlinear"),
    ("unknown coupling", lambda: build_model("nonlinear", rotor_coupling="both"),
     "unknown rotor_coupling 'both'", "allowed: none, as_printed, energy"),
    ("coupling on rigid", lambda: build_model("rigid", rotor_coupling="energy"), "rigid",
     "allows only 'none'"),
]


@pytest.mark.parametrize("make, field, allowed", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_parameters_raise_naming_field_and_range(make, field, allowed):
    with pytest.raises(ValueError) as err:
        make()
    assert field in str(err.value)
    assert allowed in str(err.value)


def test_random_parameters_draw_what_uniform_draws():
    """fjmodel.testing draws a parameter set's numbers in one rng.random call and maps
    them as low + (high - low) * d: what rng.uniform(low, high) gives, bit for bit, and
    leaving the stream where one uniform call per number leaves it."""
    import numpy as np
    from fjmodel.testing import random_parameters
    bounds = [(0.5, 5.0), (0.2, 5.0), (0.2, 0.8), (0.5, 2.0), (0.05, 2.0), (50.0, 1000.0),
              (50.0, 2000.0), (0.0, 1000.0), (0.0, 0.9), (100.0, 5000.0), (1.0, 100.0),
              (0, 1), (0, 100), (0, 3), (1, 200)]
    a, b = np.random.default_rng(11), np.random.default_rng(11)
    d = b.random(4000)
    for k in range(4000):
        low, high = bounds[k % len(bounds)]
        assert a.uniform(low, high) == low + (high - low) * d[k]
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    random_parameters(a, 3)
    b.random(16 * 3)
    assert a.random() == b.random()
