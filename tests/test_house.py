"""The first page's greenhouse (quiltroll.web.house): its five numbers to a complete scenario."""

from __future__ import annotations

import dataclasses

import pytest

from quiltroll import presets, scenario_io
from quiltroll.web import house


@pytest.mark.parametrize("name", sorted(presets.templates()))
def test_a_template_unchanged_gives_its_own_scenario(name):
    # the rules (quilt over the arc plus the template's length on the ground, the template's mean
    # row, the tube's mass per metre) recover what each template file states by hand
    want = scenario_io.load(presets.templates()[name]).to_dict()
    got = house.scenario_dict(house.of_template(name))
    assert got == want
    assert house.label(house.of_template(name)) == name


def test_a_longer_house_scales_the_quilt_and_shaft_by_hand():
    h = house.of_template("liaoshen_60x8")
    assert (h.length_m, h.span_m, h.ridge_height_m, h.thickness_m) == (60.0, 6.8, 3.8, 0.03)
    assert h.areal_density_kg_m2 == pytest.approx(2.4)  # 80 kg/m^3 x 3 cm
    d = house.scenario_dict(dataclasses.replace(h, length_m=90.0, thickness_m=0.02, areal_density_kg_m2=1.5))
    assert d["greenhouse"]["length_m"] == d["quilt"]["width_m"] == 90.0
    assert d["shaft"]["mass_kg"] == pytest.approx(425.0 * 90 / 60, abs=0.05)  # the same tube, 7.08 kg/m
    assert d["quilt"]["density_kg_m3"] == pytest.approx(75.0)  # 1.5 kg/m^2 over 2 cm
    assert d["quilt"]["length_m"] == 8.3 and d["quilt"]["rows"] == 166  # the roof did not change
    assert house.label(dataclasses.replace(h, length_m=90.0)) == "liaoshen_60x8 (greenhouse length 90 m)"


def test_a_wider_roof_lengthens_the_quilt_by_its_arc():
    # the 80 m template's roof (8.5 m run, 4.5 m ridge) on the 60 m house: its quilt covers the
    # 80 m template's arc (9.78 m, stated in its file) plus liaoshen's 0.36 m on the ground
    h = dataclasses.replace(house.of_template("liaoshen_60x8"), span_m=8.5, ridge_height_m=4.5)
    d = house.scenario_dict(h)
    assert d["quilt"]["length_m"] == pytest.approx(9.78 + 0.36, abs=0.01)
    assert d["quilt"]["rows"] == round(d["quilt"]["length_m"] / (8.3 / 166))  # 5 cm rows kept


@pytest.mark.parametrize("change, key, text", [
    ({"thickness_m": 0.0005}, "thickness_m", "quilt thickness: must be at least 0.5 and at most 50 cm; got 0.05 cm"),
    ({"length_m": -3.0}, "length_m", "greenhouse length (along the ridge): must be > 0 and at most 500 m; got -3 m"),
    ({"areal_density_kg_m2": 0.0}, "areal_density_kg_m2", "quilt mass: must be > 0 kg/m^2; got 0 kg/m^2"),
    # the template's roof leaves the ridge at 10 deg: a 30 m run needs a ridge above 30 tan 10 = 5.29 m
    ({"span_m": 30.0, "ridge_height_m": 1.0}, "ridge_height_m",
     "ridge height: must be more than 5.29 m for a 30 m front roof (the template's roof leaves the ridge at 10 deg)"),
    # issue 40 item 4: the density's bound, 2000 kg/m^3, is 60 kg/m^2 on a 3 cm quilt
    ({"areal_density_kg_m2": 61.0}, "areal_density_kg_m2", "quilt mass: at most 60 kg/m^2 for a 3 cm quilt; got 61"),
    # 6.8 tan 10 = 1.199 m; and below 90 deg at the foot, 6.8 tan 50 = 8.10 m
    ({"ridge_height_m": 0.01}, "ridge_height_m", "ridge height: must be more than 1.2 m for a 6.8 m front roof"),
    ({"ridge_height_m": 9.0}, "ridge_height_m", "ridge height: must be less than 8.1 m for a 6.8 m front roof"),
])
def test_an_input_out_of_range_is_named_in_its_own_words(change, key, text):
    with pytest.raises(house.HouseError) as info:
        house.scenario_dict(dataclasses.replace(house.of_template("liaoshen_60x8"), **change))
    assert info.value.input == key
    assert info.value.text.startswith(text)
    assert "\n" not in info.value.text


def test_an_input_box_converts_its_display_unit_exactly():
    # 1.1 cm is the 0.011 m a TOML gives (1.1 / 100 in floats is 0.011000000000000001), and
    # 0.033 m shows as 3.3 cm (0.033 x 100 is 3.3000000000000003): the first page's boxes did
    # both in floats before
    assert 1.1 / 100 != 0.011 and 0.033 * 100 != 3.3  # the floats' way, which the boxes must not take
    assert house.value("thickness_m", "1.1") == 0.011
    assert house.text("thickness_m", 0.033) == "3.3"
    assert house.value("length_m", " 60 ") == 60.0 and house.text("length_m", 60.0) == "60"
    assert house.unit("thickness_m") == "cm" and house.unit("areal_density_kg_m2") == "kg/m^2"
    with pytest.raises(house.HouseError) as info:
        house.value("length_m", "sixty")
    assert info.value.input == "length_m"
    assert info.value.text == "greenhouse length (along the ridge): must be a number, > 0 and at most 500 m; got 'sixty'"


def test_a_thick_quilt_takes_fewer_longer_rows():
    # issue 40 item 4: 500 m, 50 cm, 50 kg/m^2 put a quilt.rows error on the span. Round fragments at
    # least 0.25 of the 0.5 m thickness long fit int(8.3 / 0.125) = 66 rows on the 8.3 m quilt
    h = dataclasses.replace(house.of_template("liaoshen_60x8"), length_m=500.0, thickness_m=0.5,
                            areal_density_kg_m2=50.0)
    assert house.scenario_dict(h)["quilt"]["rows"] == 66
