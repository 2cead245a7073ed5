"""Linearize your arm for python-control
=====================================

Linearize your arm under the composite law and hand it to python-control.

    python examples/linearize_my_arm.py [OUT_DIR]

The vertical 3-link arm (examples/arms/vertical_3link.toml) at rest in a configuration,
its springs holding it against gravity, under the transpose-Jacobian law with the gains
of examples/settings/vertical_3link_nonadaptive.toml frozen: δẋ = A δx + B δy_m,
δy_p = C δx. python-control gives the poles, the damping of the slowest modes and the
Bode plot from the commanded x to the end effector's x (a PNG in OUT_DIR). Needs the
``control`` extra (pip install 'fjmodel[control]').
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import fjmodel as fj

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent


def main(out: Path) -> None:
    import control
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    params = fj.load_parameters(HERE / "arms" / "vertical_3link.toml")
    gains, _ = fj.load_settings(HERE / "settings" / "vertical_3link_nonadaptive.toml")
    model = fj.build_model("linear", params)
    x = model.rest_state(fj.inverse_kinematics((0.8, 0.3), (0.6, 0.45, 0.3), "up"))
    y = fj.Kinematics(params).task_output(x[:3], x[3:6])
    lin = fj.linearize(model, x, y, [gains.kp, gains.kp, gains.kd, gains.kd], gains.kv,
                    kn=gains.kn, gc=gains.gravity_compensation)
    sys_ = lin.to_control()
    poles = np.sort_complex(control.poles(sys_))
    print(f"{len(poles)} poles; spectral abscissa {lin.spectral_abscissa:.4g} 1/s "
          "(one at 0: the self-motion, damped but not held)")
    for p in poles[np.argsort(np.abs(poles))][:8]:
        zeta = -p.real / abs(p) if abs(p) > 0 else 1.0
        print(f"  {p.real:10.3f} {p.imag:+10.3f}j   |p| = {abs(p):8.3f} rad/s, zeta = {zeta:.3f}")
    siso = sys_[0, 0]                      # x_target -> x_p
    omega = np.logspace(-1, 3, 400)
    mag, phase, w = control.frequency_response(siso, omega)
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
    a.semilogx(w, 20 * np.log10(np.abs(mag)))
    a.set_ylabel("|x_p / x_target| [dB]")
    b.semilogx(w, np.degrees(phase))
    b.set_ylabel("phase [deg]")
    b.set_xlabel("ω [rad/s]")
    a.set_title("vertical 3-link arm, transpose-Jacobian law, linearized at rest")
    fig.tight_layout()
    fig.savefig(out / "bode_vertical_3link.png", dpi=110)
    print(f"Bode plot: {out / 'bode_vertical_3link.png'}; DC gain x -> x: "
          f"{control.dcgain(siso):.4f}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
