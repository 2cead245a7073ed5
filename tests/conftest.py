"""Shared test helpers: a tight reference integrator (CasADi cvodes, Adams: these
conservative runs are not stiff, and Adams keeps energy far better than BDF)."""

import casadi as ca
import numpy as np
import pytest


def integrate(model, x0, tau, t_end, n_out=201, tol=1e-12):
    """States of ``model`` at ``n_out`` times in [0, t_end] under constant torque ``tau``."""
    f = model.functions["forward_dynamics"]
    nx = model.state.size
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", model.n_links)
    p = ca.SX.sym("p", model.p.shape[0])
    grid = np.linspace(0.0, t_end, n_out)
    F = ca.integrator("F", "cvodes", {"x": x, "p": ca.vertcat(u, p), "ode": f(x, u, p)}, 0.0,
                      grid[1:], {"abstol": tol, "reltol": tol, "max_num_steps": 10**7,
                       "linear_multistep_method": "adams"})
    xs = np.asarray(F(x0=x0, p=np.concatenate([np.ravel(tau), model.p]))["xf"]).T
    return grid, np.vstack([np.asarray(x0, float), xs])


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def _argparse_error(argv) -> bool:
    """True when argparse itself refuses ``argv`` (it exits rather than returning)."""
    import contextlib
    import io

    from fjmodel.cli import _unknown_options, parser
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            ap = parser(argv)
            _unknown_options(ap, argv)
            ap.parse_args(argv)
    except SystemExit:
        return True
    return False


def check_cli_error(argv, message: str, code: int, capsys) -> None:
    """``fjm argv`` fails with exit ``code`` and one line on stderr holding ``message``,
    no traceback."""
    from fjmodel.cli import main
    if _argparse_error(argv):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == code
    else:
        assert main(argv) == code
    err = capsys.readouterr().err
    assert message in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
