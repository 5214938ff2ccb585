"""The schema-generated parameter panel."""

from __future__ import annotations

import pytest
from qtpy import QtCore, QtWidgets

from vislight.models import BoolParam, ChoiceParam, ColorParam, FloatParam, IntParam
from vislight.models.measured import Measured
from vislight.ui.params import QtChoiceBox, QtParamPanel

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


def test_a_long_choice_list_filters_as_you_type(qtbot):
    """The measured model's 159 materials: typing filters the list, a pick or Enter chooses,
    text that names no choice is put back (never sent as a value)."""
    panel = QtParamPanel(Measured.all_params(), {"material": "gold-metallic-paint"})
    qtbot.addWidget(panel)
    panel.show()
    box = panel.editors["material"]
    assert isinstance(box, QtChoiceBox) and box.count() == 159
    assert panel.value("material") == "gold-metallic-paint"
    seen = []
    panel.valueChanged.connect(lambda n, v: seen.append((n, v)))
    completer = box.completer()
    completer.setCompletionPrefix("BBALL")  # anywhere in the name, any case
    found = [
        completer.completionModel().index(i, 0).data() for i in range(completer.completionCount())
    ]
    assert found == [n for n in Measured.all_params()[0].choices if "bball" in n]
    assert "white-diffuse-bball" in found
    box.lineEdit().setText("white-diffuse-bball")
    qtbot.keyClick(box.lineEdit(), QtCore.Qt.Key_Return)
    assert seen == [("material", "white-diffuse-bball")]
    assert panel.value("material") == "white-diffuse-bball"
    box.lineEdit().setText("no such materia")
    box.lineEdit().editingFinished.emit()
    assert box.lineEdit().text() == "white-diffuse-bball" and len(seen) == 1
    panel.set_value("material", "chrome", emit=False)
    assert panel.value("material") == "chrome" and box.currentText() == "chrome"
    panel.reset("material")
    assert seen[-1] == ("material", "gold-metallic-paint")
