"""Vehicle file loading and validation."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from railride.errors import InputError
from railride.vehicle import default_vehicle_path, default_vehicle_text, load_vehicle


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "car.toml"
    p.write_text(text)
    return p


def _edit(key: str, new: str) -> str:
    """Default file with the line of ``key`` (first match) replaced by ``key = new``."""
    text = default_vehicle_text()
    pattern = re.compile(rf"^{re.escape(key)}\s*=.*$", re.M)
    assert pattern.search(text), key
    return pattern.sub(f"{key} = {new}", text, count=1)


def test_default_vehicle_has_seed_table_a_values():
    v = load_vehicle()
    # Seed Table A.
    assert v.carbody.mass == 34250.0
    assert v.bogie.mass == 3000.0 and v.wheelset.mass == 1800.0
    assert v.primary.spring_stiffness_z == 1.3e6 and v.primary.damper_coefficient == 15e3
    assert v.secondary.air_spring_stiffness_z == 0.35e6
    assert v.secondary.vertical_damper_coefficient == 40e3
    assert v.bogie.semi_base * 2 == 19.0 and v.wheelset.semi_wheelbase * 2 == 2.5
    # Tare axle load 12 t (Table A): masses add up to it within 1 %.
    assert v.total_mass / 4 == pytest.approx(12000.0, rel=0.01)


def test_default_path_and_text_agree():
    assert tomllib.loads(default_vehicle_text()) == tomllib.loads(default_vehicle_path().read_text())


def test_axle_positions_front_first():
    v = load_vehicle()
    assert v.axle_x == (10.75, 8.25, -8.25, -10.75)


@pytest.mark.parametrize("key,value,fragment", [
    ("mass", "-34250.0", "carbody.mass"),
    ("mass", '"heavy"', "carbody.mass"),
    ("spring_stiffness_z", "0.0", "primary.spring_stiffness_z"),
    ("semi_wheelbase", "12.0", "wheelbase longer than the bogie base"),
    ("poisson", "0.7", "carbody.shell.poisson"),
    ("first_bending_damping", "nan", "carbody.first_bending_damping"),
    ("window_count_per_side", "2.5", "window_count_per_side"),
    ("schema", "2", "schema"),
])
def test_bad_values_name_the_key(tmp_path, key, value, fragment):
    with pytest.raises(InputError, match=re.escape(fragment)) as info:
        load_vehicle(_write(tmp_path, _edit(key, value)))
    assert "\n" not in str(info.value)
    assert "car.toml" in str(info.value)


def test_unknown_key(tmp_path):
    text = default_vehicle_text().replace("[bogie]\n", "[bogie]\nmas = 3.0\n")
    with pytest.raises(InputError, match=r"unknown key 'bogie.mas'"):
        load_vehicle(_write(tmp_path, text))


def test_missing_key(tmp_path):
    text = re.sub(r"^anti_roll_bar_stiffness.*$", "", default_vehicle_text(), flags=re.M)
    with pytest.raises(InputError, match=r"missing key 'secondary.anti_roll_bar_stiffness'"):
        load_vehicle(_write(tmp_path, text))


def test_missing_table(tmp_path):
    text = default_vehicle_text().replace("[axlebox]", "[axlebox_x]")
    with pytest.raises(InputError, match="axlebox"):
        load_vehicle(_write(tmp_path, text))


def test_bad_toml_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="not valid TOML"):
        load_vehicle(_write(tmp_path, "mass = = 3"))
    with pytest.raises(InputError, match="not found"):
        load_vehicle(tmp_path / "nope.toml")


def _stated_mass_line(text: str) -> re.Match:
    """The ``mass = ...`` line of ``[carbody]`` (the first ``mass`` key of the file)."""
    m = re.search(r"^mass\s*=.*$", text[text.index("[carbody]"):], re.M)
    assert m is not None
    return m


def test_stated_carbody_mass_is_checked_against_build_up(tmp_path):
    from railride.carbody_fe.buildup import carbody_mass_properties

    built = carbody_mass_properties(load_vehicle()).mass
    text = default_vehicle_text()
    start = text.index("[carbody]")
    line = _stated_mass_line(text)
    bad = text[:start + line.start()] + "mass = 30000.0" + text[start + line.end():]
    with pytest.raises(InputError, match=r"carbody\.mass") as info:
        load_vehicle(_write(tmp_path, bad))
    msg = str(info.value)
    assert "\n" not in msg and "car.toml" in msg
    assert "30000" in msg and f"{built:.6g}" in msg  # the stated and the built-up value
    # Within the 2 % tolerance the same file loads; the check is two-sided.
    for factor, ok in ((1.015, True), (0.985, True), (1.03, False), (0.97, False)):
        edited = (text[:start + line.start()] + f"mass = {built * factor:.1f}"
                  + text[start + line.end():])
        if ok:
            assert load_vehicle(_write(tmp_path, edited)).carbody_mass == pytest.approx(built)
        else:
            with pytest.raises(InputError, match=r"carbody\.mass"):
                load_vehicle(_write(tmp_path, edited))


def test_stated_carbody_mass_is_optional(tmp_path):
    text = default_vehicle_text()
    start = text.index("[carbody]")
    line = _stated_mass_line(text)
    v = load_vehicle(_write(tmp_path, text[:start + line.start()] + text[start + line.end():]))
    assert v.carbody.mass is None
    assert v.carbody_mass == pytest.approx(load_vehicle().carbody_mass)


@pytest.mark.parametrize("old,new,fragment", [
    ('attachment = "roof"', 'attachment = "wall"', "carbody.equipment[0].attachment"),
    ('region = "floor"', 'region = "wall"', "carbody.distributed[0].region"),
])
def test_bad_choice_names_the_array_key(tmp_path, old, new, fragment):
    text = default_vehicle_text()
    assert old in text
    with pytest.raises(InputError, match=re.escape(fragment)) as info:
        load_vehicle(_write(tmp_path, text.replace(old, new, 1)))
    msg = str(info.value)
    assert "\n" not in msg and "car.toml" in msg and "'wall'" in msg


def test_equipment_footprint_outside_body(tmp_path):
    v = load_vehicle()
    i, item = next((i, e) for i, e in enumerate(v.carbody.equipment) if e.x > 0 and e.y == 0.0
                   and e.attachment == "floor" and e.x + e.length / 2 > 0.45 * v.carbody.length)
    text = default_vehicle_text()
    # Move the item so that its footprint just passes the front end of the body.
    x_new = v.carbody.length / 2 - item.length / 2 + 0.05
    old = f"x = {item.x}\n"
    pos = text.index(f'name = "{item.name}"')
    at = text.index(old, pos)
    bad = text[:at] + f"x = {x_new}\n" + text[at + len(old):]
    with pytest.raises(InputError, match=re.escape(f"carbody.equipment[{i}]")) as info:
        load_vehicle(_write(tmp_path, bad))
    msg = str(info.value)
    assert "\n" not in msg and item.name in msg and "footprint" in msg
    # Just inside, it loads.
    x_ok = v.carbody.length / 2 - item.length / 2 - 0.05
    assert load_vehicle(_write(tmp_path, text[:at] + f"x = {x_ok}\n"
                               + text[at + len(old):])).carbody.equipment[i].x == x_ok
