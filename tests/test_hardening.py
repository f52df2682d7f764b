"""Edges a user or a client touches, and tests that catch the bug they exist for:
Hertz E′ and K by hand, friction direction and dissipation, strict configs, resume
checks, output paths, model-file integrity and atomic promotion."""
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from scipy.special import ellipe, ellipk

from highfi import ModelParams
from highfi.model import _kernels as kern
from highfi.model.assembly import assemble, operating_point
from highfi.model.geometry import curvature_sum_1_m, effective_modulus_Pa, hertz_constant
from highfi.model.twin import mechanical_energy_J, pedestal_force


# ------------------------------------------------------------------------------ Hertz by hand
def test_effective_modulus_worked_numbers():
    """E′ = 2/((1−ν1²)/E1 + (1−ν2²)/E2): Si3N4 on Si3N4 = 310e9/(1 − 0.27²) = 334.4 GPa;
    steel on steel (207.5 GPa, 0.3) = 228.0 GPa (Hamrock & Brewe's E′, Harris Table 6.1)."""
    p = ModelParams()
    assert effective_modulus_Pa(p.ball_material, p.ring_material) == pytest.approx(334.376e9, rel=1e-4)
    steel = p.pedestal_material.__class__("s", 2.075e11, 0.3, 7850.0, 1.2e-5)
    assert effective_modulus_Pa(steel, steel) == pytest.approx(228.02e9, rel=1e-4)


@pytest.mark.parametrize("race", ["inner", "outer"])
def test_hertz_constant_against_exact_solution_with_hand_modulus(race):
    """K of the exact Hertz point contact (elliptic integrals solved for the ellipticity),
    with E′ = 334.376 GPa typed in, not taken from the module: within 3 % of the module's
    Hamrock–Brewe K. A factor-2 error in E′ moves K by 2×."""
    b = ModelParams().bearing
    inv_rx, inv_ry, _ = curvature_sum_1_m(b, race)
    E_hand = 310e9 / (1 - 0.27 ** 2)
    from scipy.optimize import brentq

    def mismatch(k):
        m = 1 - 1 / k ** 2
        F, E = ellipk(m), ellipe(m)
        return (inv_rx / inv_ry) - ((k * k * E - F) / (F - E))

    k = brentq(mismatch, 1.0001, 50.0)
    m = 1 - 1 / k ** 2
    F, E = ellipk(m), ellipe(m)
    R = 1 / (inv_rx + inv_ry)
    K_exact = math.pi * k * E_hand * math.sqrt(2 * E * R / (9 * F ** 3))
    K = hertz_constant(b, race, ModelParams().ball_material, ModelParams().ring_material)
    assert K == pytest.approx(K_exact, rel=0.03)


# ------------------------------------------------------------------------------ friction
def _contact_state(params, temperature_K=600.0):
    asm = assemble(params, operating_point(params, temperature_K, 18000.0))
    q = asm.equilibrium.q.copy()
    half = 0.5 * asm.p[kern.P_DELTA]
    q[kern.Q_YO], q[kern.Q_ZO] = half + 1e-6, 0.0  # touching the bore at 3 o'clock, 1 µm in
    return asm, q


def test_friction_opposes_the_slip(params):
    asm, q = _contact_state(params)
    for vz in (0.1, -0.1):
        v = np.zeros_like(q)
        v[kern.Q_ZO] = vz  # sliding along the bore
        fy, fz, qp, fp, _ = pedestal_force(q, v, asm.p)
        assert qp > 0 and fz * vz < 0  # the tangential force opposes the sliding velocity
        acc, diag = np.empty_like(q), np.empty(kern.N_DIAG)
        kern.rhs(0.0, q, v, acc, asm.p, asm.ball_d, asm.psi0, diag)
        assert diag[kern.D_FP] == pytest.approx(fp, rel=1e-9)


def test_friction_alone_removes_energy(params):
    """Damping, unbalance and rotation off: with friction the ring sliding along the bore
    bottom (where it rests at equilibrium) loses energy; without it the energy is conserved
    (RK4 drift only)."""
    asm = assemble(params, operating_point(params, 600.0, 18000.0))
    q0 = asm.equilibrium.q.copy()
    p = asm.p.copy()
    for i in (kern.P_ZETA, kern.P_CS, kern.P_CB, kern.P_CP, kern.P_CT, kern.P_CAX, kern.P_CXI, kern.P_U, kern.P_OMEGA,
              kern.P_OMEGAC, kern.P_MUS, kern.P_CTS):   # the bore's friction alone: no dampers, no shoulder
        p[i] = 0.0
    losses = {}
    for f in (0.2, 0.0):
        p[kern.P_F] = f
        q = q0.copy()
        v = np.zeros_like(q)
        v[kern.Q_YO] = 0.05  # sideways: tangential to the bore at its bottom
        e0 = mechanical_energy_J(q, v, p, asm.ball_d, asm.psi0)
        kern.integrate_rk4(q, v, np.zeros(kern.N_STRETCH), p, asm.ball_d, asm.psi0, 0.0, 0.5e-6, 4000, 4000, 1, np.zeros((1, kern.N_REC)),
                           np.zeros(kern.N_ACC))
        losses[f] = e0 - mechanical_energy_J(q, v, p, asm.ball_d, asm.psi0)
    kin0 = 0.5 * p[kern.P_MO] * 0.05 ** 2
    assert losses[0.2] > 0.05 * kin0, losses
    assert abs(losses[0.0]) < 0.01 * kin0


# ------------------------------------------------------------------------------ configs
@pytest.mark.parametrize("text,needle", [
    ('{"pedestal_material": {"thermal_expansion_1_K": "1.25e-5"}}', "must be a number"),
    ('{"dynamics": {"rotor_mass_kg": true}}', "must be a number"),
    ('{"dynamics": {"rotor_mass_kg": 1e300}}', "outside the allowed range"),
    ('{"bearing": {"ball_count": "abc"}}', "ball_count"),
    ('{"bearing": {"ball_count": 17.5}}', "ball_count"),
    ('{"dynamics": {"rotor_mass_kg": [' + ",".join(["1"] * 200000) + ']}}', "single value"),
    ("[" * 100000 + "]" * 100000, "nested"),
])
def test_bad_config_one_line_exit_2(tmp_path, capsys, text, needle):
    from advisor.cli import main

    f = tmp_path / "p.json"
    f.write_text(text)
    assert main(["clearance", "--temperature-K", "300", "--config", str(f)]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and len(err) < 400


def test_integral_float_ball_count_and_invalid_utf8(tmp_path, capsys):
    p = ModelParams.from_dict({"bearing": {"ball_count": 17.0}})
    assert p.bearing.ball_count == 17 and isinstance(p.bearing.ball_count, int)
    from advisor.cli import main

    f = tmp_path / "p.toml"
    f.write_bytes(b"[bearing]\nball_count = 17\n# \xff\xfe\n")
    assert main(["clearance", "--temperature-K", "300", "--config", str(f)]) == 2
    assert "UTF-8" in capsys.readouterr().err


# ------------------------------------------------------------------------------ output paths
def test_output_path_policy(tmp_path, capsys):
    from advisor.cli import main

    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    cases = [
        (["clearance", "--temperature-K", "300", "--plot", str(blocker / "c.png")], "is a file, not a folder"),
        (["clearance", "--temperature-K", "300", "--plot", str(tmp_path / "c.jpg")], ".png"),
        (["simulate", "--temperature-K", "300", "--speed-rpm", "18000", "--out", str(blocker / "run")], "not a folder"),
        (["modes", "--temperature-K", "300", "--speed-rpm", "10000:20000:5000", "--plot", str(blocker / "c.png")],
         "not a folder"),
    ]
    for args, needle in cases:
        assert main(args) == 2, args
        err = capsys.readouterr().err
        assert needle in err and err.count("\n") == 1, err


# ------------------------------------------------------------------------------ campaigns resume
def test_resume_refuses_other_params_and_other_duration(tmp_path):
    from surrogate.campaign import make_design, run_campaign
    from surrogate.campaign.store import DatasetError

    d = make_design("grid", {"temperature_K": (300.0, 600.0), "speed_rpm": (15000.0, 20000.0)}, 0, levels=2)
    path = tmp_path / "ds.parquet"
    run_campaign(path, d, 1, ModelParams(), workers=1, progress=False, duration_s=0.02)
    before = path.read_bytes()
    with pytest.raises(DatasetError, match="other model parameters"):
        run_campaign(path, d, 2, ModelParams().replace(**{"loads.friction": 0.3}), workers=1, progress=False,
                     duration_s=0.02)
    with pytest.raises(DatasetError, match="duration-s"):
        run_campaign(path, d, 2, ModelParams(), workers=1, progress=False, duration_s=0.05)
    with pytest.raises(DatasetError, match="seed"):
        run_campaign(path, d, 2, ModelParams(), workers=1, progress=False, duration_s=0.02, seed=3)
    assert path.read_bytes() == before


# ------------------------------------------------------------------------------ model files
@pytest.fixture(scope="module")
def model_copy(tmp_path_factory):
    from surrogate.persist import load_reference, save_model

    d = tmp_path_factory.mktemp("m") / "model"
    save_model(load_reference(), d)
    return d


def _fresh(model_copy, tmp_path):
    import shutil

    d = tmp_path / "model"
    shutil.copytree(model_copy, d)
    return d


@pytest.mark.parametrize("edit", ["y_mean", "params", "drop_hash", "outside", "stray"])
def test_any_edit_of_a_model_directory_is_refused(model_copy, tmp_path, edit):
    from surrogate.persist import ModelFileError, load_model

    d = _fresh(model_copy, tmp_path)
    card_path = d / "model_card.json"
    card = json.loads(card_path.read_text())
    if edit == "y_mean":
        meta = card["estimators"]["rms_velocity_mm_s"]["meta"]
        key = next(k for k in meta if isinstance(meta[k], (int, float)) and not isinstance(meta[k], bool))
        meta[key] = float(meta[key]) * 1.5 + 1.0
    elif edit == "params":
        card["params"]["dynamics"]["rotor_mass_kg"] = 4.0
    elif edit == "drop_hash":
        card["files"].pop("domain.safetensors")
    elif edit == "outside":
        card["estimators"]["rms_velocity_mm_s"]["file"] = "../elsewhere.safetensors"
    if edit != "stray":
        card_path.write_text(json.dumps(card))
    else:
        (d / "notes.txt").write_text("hello")
    with pytest.raises(ModelFileError):
        load_model(d)


def test_saved_files_follow_the_umask(model_copy):
    mask = os.umask(0)
    os.umask(mask)
    for f in model_copy.iterdir():
        assert (f.stat().st_mode & 0o777) == (0o666 & ~mask), f.name


_PROMOTER = r"""
import sys
from surrogate.persist import load_model, save_model
src, dst = sys.argv[1], sys.argv[2]
m = load_model(src)
print("ready", flush=True)
while True:
    save_model(m, dst)
"""


def test_promotion_is_atomic_under_kill(model_copy, tmp_path):
    """A process promotes a model again and again; SIGKILL at random instants: the path
    always holds a complete model that loads."""
    from surrogate.persist import load_model

    dst = tmp_path / "promoted"
    rng = np.random.default_rng(0)
    for _ in range(6):
        proc = subprocess.Popen([sys.executable, "-c", _PROMOTER, str(model_copy), str(dst)], stdout=subprocess.PIPE,
                                text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(float(rng.uniform(0.05, 0.4)))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if dst.exists():
            m = load_model(dst)  # complete, or this raises
            from surrogate.model import ALL_TARGETS

            assert len(m.targets) == len(ALL_TARGETS)
