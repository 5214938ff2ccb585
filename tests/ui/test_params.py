"""The schema-generated parameter panel."""

from __future__ import annotations

import pytest
from qtpy import QtCore, QtWidgets

from vislight.models import BoolParam, ChoiceParam, ColorParam, FloatParam, IntParam
from vislight.ui.params import QtParamPanel

PARAMS = (
    FloatParam("shininess", 32.0, 0.0, 10000.0, 1.0, description="exponent", log=True),
    FloatParam("alpha", 0.2, 1e-4, 1.0, 0.005, description="slope", unit="rad"),
    IntParam("bands", 3, 1, 16),
    BoolParam("flag", True),
    ColorParam("tint", (1.0, 0.5, 0.25)),
    ChoiceParam("form", "a", ("a", "b")),
)


@pytest.fixture
def panel(qtbot):
    p = QtParamPanel(PARAMS)
    qtbot.addWidget(p)
    p.show()
    return p


def test_one_editor_per_parameter_with_schema_metadata(panel):
    assert set(panel.editors) == {p.name for p in PARAMS}
    alpha = panel.editors["alpha"]
    assert alpha.spin.minimum() == pytest.approx(1e-4) and alpha.spin.maximum() == 1.0
    assert (
        alpha.spin.suffix() == " rad"
        and "slope" in alpha.toolTip()
        and "[0.0001, 1]" in alpha.toolTip()
    )
    assert isinstance(panel.editors["flag"], QtWidgets.QCheckBox)
    assert isinstance(panel.editors["form"], QtWidgets.QComboBox)
    assert panel.values() == {
        "shininess": 32.0,
        "alpha": 0.2,
        "bands": 3,
        "flag": True,
        "tint": (1.0, 0.5, 0.25),
        "form": "a",
    }


def test_log_slider_spreads_a_wide_range(panel, qtbot):
    ed = panel.editors["shininess"]
    # A default of 32 in [0, 10000] sits mid-slider on a log(1 + x) scale, not at the far left.
    assert 0.3 < ed.slider.value() / ed.slider.maximum() < 0.5
    seen = []
    panel.valueChanged.connect(lambda n, v: seen.append((n, v)))
    ed.slider.setValue(ed.slider.maximum())
    assert seen[-1] == ("shininess", 10000.0)
    ed.slider.setValue(0)
    assert seen[-1] == ("shininess", 0.0)
    values = [ed.slider_to_value(i) for i in range(0, 1001, 50)]
    assert values == sorted(values)


def test_values_stay_in_range_and_reset(panel, qtbot):
    seen = []
    panel.valueChanged.connect(lambda n, v: seen.append((n, v)))
    ed = panel.editors["alpha"]
    ed.spin.setValue(5.0)  # the spin box clamps to the schema's range
    assert panel.value("alpha") == 1.0
    qtbot.mouseClick(panel.findChild(QtWidgets.QToolButton, "reset_alpha"), QtCore.Qt.LeftButton)
    assert panel.value("alpha") == 0.2 and seen[-1] == ("alpha", 0.2)
    panel.set_value("bands", 7)
    assert seen[-1] == ("bands", 7)
    panel.set_value("tint", (0.0, 1.0, 0.0), emit=False)
    assert panel.value("tint") == (0.0, 1.0, 0.0) and seen[-1] == ("bands", 7)
