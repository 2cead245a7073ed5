"""The paper's set-up (Section VI), in one place.

Every default of the library, the CLI, the generated ``fj_config.h``, the benchmarks and
the README comes from here, so that ``simulate(build_model("linear"), square(),
MsacSettings())`` is the paper's adaptive run and ``NonadaptiveSettings()`` its nonadaptive
one, with no other argument.

Printed in the paper: the gains (Γ, σ, K_p, K_d, K_v), the square (12.6 m, 15 s a side,
counterclockwise from rest at the lower-right corner). Not printed, found by
``fjm calibrate`` (the search and its evidence are stored in ``calibration.json``; a test
checks that the two agree):

* the elbow of the initial configuration (up: q2 > 0);
* what each law compares the end effector with: the nonadaptive law the raw command u_m,
  MSAC the reference model's position with the command's velocity,
  y_m = [x_m, y_m, ẋ_d, ẏ_d] (``Tracks.REFERENCE_POSITION``);
* the reference model of eq. (49): a second-order filter of x_d, y_d with the ω_n and ξ
  below, started at rest on the first corner.

This module holds numbers and names only (it imports one name of ``core``, the lowest
wing), so every wing above core may read it.
"""

from ..core.energies import PAPER_ROTOR_COUPLING

#: MSAC adaptation, eqs. (42)-(43): Γ_pp = Γ_pi = 150, Γ_dp = Γ_di = 25
PAPER_GAMMA_PP = 150.0
PAPER_GAMMA_PI = 150.0
PAPER_GAMMA_DP = 25.0
PAPER_GAMMA_DI = 25.0
#: σ-modification of eq. (43)
PAPER_SIGMA_P = 0.008
PAPER_SIGMA_D = 0.023
#: fast term of eq. (38), both laws [N·m·s/rad]
PAPER_KV = 35.0
#: nonadaptive slow term: K_p = diag(7) [N/m], K_d = diag(10) [N·s/m]
PAPER_KP = 7.0
PAPER_KD = 10.0

#: the tracked signal of each law (``gains.Tracks`` values)
PAPER_NONADAPTIVE_TRACKS = "command"
PAPER_MSAC_TRACKS = "reference_position"
#: the reference model, eq. (49) (``gains.ReferenceSettings`` fields)
PAPER_REFERENCE_FORM = "second_order"
PAPER_REFERENCE_WN = 9.3991          # rad/s
PAPER_REFERENCE_XI = 0.8494
PAPER_REFERENCE_INITIAL = "at_rest"
#: inverse-kinematics branch of the start (``trajectory.Elbow`` value)
PAPER_ELBOW = "up"

#: the square: side [m], time per side [s] (0.84 m/s), centred on the base
PAPER_SQUARE_SIDE = 12.6
PAPER_TIME_PER_SIDE = 15.0

#: beyond the paper (its arm has two links, so it never uses it): the null-space damping
#: K_n [N·m·s/rad] of both laws on a redundant arm (n > 2, ``composite.null_space_term``)
NULL_SPACE_DAMPING = 10.0
#: and the fraction G_c of gravity both laws compensate on an arm under gravity
#: (``composite.gravity_term``; the paper's arm is horizontal)
GRAVITY_COMPENSATION = 1.0

#: the rotor coupling of the paper's nonlinear model: eq. (16) as printed (declared in
#: ``core.energies``; ``ModelKind.default_coupling_for`` is the rule at every entry point:
#: this on the paper's arm, ``energy`` on any other)
PAPER_NONLINEAR_COUPLING = PAPER_ROTOR_COUPLING.value


#: the paper's set-up as one named preset: the default of every setting a law's settings
#: class, the reference model and the tracked signals declare, by key (``settings.setting``)
PAPER = {
    "msac.gamma_pp": PAPER_GAMMA_PP, "msac.gamma_pi": PAPER_GAMMA_PI,
    "msac.gamma_dp": PAPER_GAMMA_DP, "msac.gamma_di": PAPER_GAMMA_DI,
    "msac.sigma_p": PAPER_SIGMA_P, "msac.sigma_d": PAPER_SIGMA_D, "msac.kv": PAPER_KV,
    "msac.kp_integral_max": float("inf"), "msac.kd_integral_max": float("inf"),
    "msac.kn": NULL_SPACE_DAMPING, "msac.gravity_compensation": GRAVITY_COMPENSATION,
    "msac.tracks": PAPER_MSAC_TRACKS,
    "nonadaptive.kp": PAPER_KP, "nonadaptive.kd": PAPER_KD, "nonadaptive.kv": PAPER_KV,
    "nonadaptive.kn": NULL_SPACE_DAMPING,
    "nonadaptive.gravity_compensation": GRAVITY_COMPENSATION,
    "nonadaptive.tracks": PAPER_NONADAPTIVE_TRACKS,
    # Slotine-Li: the paper prints none; study.sli.gain_rule's choice (SliSettings)
    "sli.lam": 10.0, "sli.kd": 20.0, "sli.gamma": 0.1, "sli.kv": PAPER_KV,
    "sli.elbow": 1.0 if PAPER_ELBOW == "up" else -1.0, "sli.prior_fraction": 0.5,
    "sli.tracks": PAPER_MSAC_TRACKS,
    "reference.form": PAPER_REFERENCE_FORM, "reference.wn": PAPER_REFERENCE_WN,
    "reference.xi": PAPER_REFERENCE_XI, "reference.initial": PAPER_REFERENCE_INITIAL,
}
#: the named presets (``settings.use_preset``)
PRESETS = {"paper": PAPER}
#: the defaults in force, read when a settings object is built (python-control's
#: ``config.defaults`` is the model): the paper's until ``settings.set_defaults`` changes
#: them; ``settings.reset_defaults`` restores the paper's
defaults = dict(PAPER)
