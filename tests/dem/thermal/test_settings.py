import pytest

from dem.thermal import ThermalSettings


def test_from_mapping_and_hint():
    s = ThermalSettings.from_mapping({"bc": "border", "directions": "zx", "border_thickness": 1e-3})
    assert s.directions == "xz" and s.axes == (0, 2)
    with pytest.raises(ValueError, match="did you mean 'zeta'"):
        ThermalSettings.from_mapping({"zetta": 1e-4})
    assert ThermalSettings(directions="all").directions == "xyz"


@pytest.mark.parametrize("kw, word", [({"bc": "wall"}, "bc"), ({"directions": "xw"}, "directions"),
                                      ({"solver": "implicit"}, "solver"), ({"zeta": 0}, "zeta"),
                                      ({"dt_factor": 1.5}, "dt_factor"), ({"border_thickness": -1.0}, "border"),
                                      ({"modulus_form": "x"}, "modulus_form"), ({"delta_t": 0}, "delta_t")])
def test_rejects_bad_values(kw, word):
    with pytest.raises(ValueError, match=word):
        ThermalSettings(**kw)
