import json

import pytest

from highfi import ModelParams, ParameterError, load_params, save_params
from highfi.model.params import BearingGeometry, Pedestal


def test_defaults_are_article_values(params):
    b = params.bearing
    assert (b.ball_count, b.ball_diameter_m, b.contact_angle_deg, b.pitch_diameter_m) == (17, 0.0095, 15.0, 0.060)
    assert params.pedestal.outer_diameter_m == 0.170 and params.thermal.initial_clearance_m == 0.003e-3
    assert params.loads.axial_load_N == 1000 and params.loads.radial_load_N == 100 and params.loads.friction == 0.2


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_round_trip(tmp_path, suffix):
    p = ModelParams().replace(**{"dynamics.rotor_mass_kg": 4.5, "thermal.initial_clearance_m": -1e-5})
    path = save_params(p, tmp_path / f"p{suffix}")
    assert load_params(path) == p


def test_partial_file_keeps_defaults(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[loads]\nradial_load_N = 250.0\n")
    p = load_params(f)
    assert p.loads.radial_load_N == 250.0 and p.loads.axial_load_N == 1000.0


def test_unknown_key_rejected(tmp_path):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"bearing": {"ball_count": 17, "ball_colour": "blue"}}))
    with pytest.raises(ParameterError, match="ball_colour"):
        load_params(f)


def test_unknown_section_rejected(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[gearbox]\nratio = 3\n")
    with pytest.raises(ParameterError, match="gearbox"):
        load_params(f)


def test_corrupt_file_rejected(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[loads\nradial = ")
    with pytest.raises(ParameterError, match="cannot parse"):
        load_params(f)


@pytest.mark.parametrize("kwargs,match", [
    ({"ball_diameter_m": 0.02}, "ball_diameter_m"),
    ({"ball_diameter_m": 0.001}, "ball_diameter_m"),
    ({"ball_diameter_m": -0.0095}, "ball_diameter_m"),
    ({"bore_m": 0.08}, "bore_m"),
    ({"ball_count": 40}, "ball"),
    ({"inner_groove_curvature": 0.49}, "inner_groove_curvature"),
    ({"contact_angle_deg": float("nan")}, "contact_angle_deg"),
])
def test_impossible_geometry_rejected(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        BearingGeometry(**kwargs)


def test_pedestal_must_fit_the_ring():
    with pytest.raises(ParameterError, match="bore"):
        ModelParams(pedestal=Pedestal(bore_m=0.09))
    with pytest.raises(ParameterError, match="bore_m"):
        Pedestal(outer_diameter_m=0.07)


def test_the_ring_seat_is_one_of_three_and_its_numbers_are_checked():
    """Issue #37's seat inputs: a seat outside floating / shoulder / clamped, a shoulder
    friction outside [0, 1] or a negative clamp force is one line naming the field."""
    from highfi.model.params import Dynamics

    for kw, needle in (({"ring_seat": "loose"}, "floating, shoulder, clamped"),
                       ({"ring_seat": 1}, "ring_seat"),
                       ({"shoulder_friction": 1.5}, "Dynamics.shoulder_friction"),
                       ({"cover_clamp_force_N": -1.0}, "Dynamics.cover_clamp_force_N"),
                       ({"tangential_stiffness_scale": 0.0}, "tangential_stiffness_scale")):
        with pytest.raises(ParameterError, match=needle):
            Dynamics(**kw)
    assert Dynamics().ring_seat == "shoulder"


def test_a_retired_key_is_refused_with_why():
    """A file, dataset or model made with the regularised friction names the key that went
    and why, instead of 'unknown key'."""
    with pytest.raises(ParameterError, match="no longer a parameter: the bore contact sticks"):
        ModelParams.from_dict({"dynamics": {"friction_regularisation_m_s": 1e-3}})
