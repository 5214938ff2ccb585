"""The user's materials folder: a MERL table added (validated, copied atomically) is a material
like the shipped ones (listed, found by name, its BRDF the table's lookup), removed again; bad
names and taken names are refused in one line."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import merl_analytic

from vislight.models import measured_data, merl_table, user_materials
from vislight.models.measured import Measured, refresh_materials


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    return tmp_path / "xdg" / "vislight" / "materials"


def test_the_folder_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    assert user_materials.folder() == tmp_path / "vislight" / "materials"
    monkeypatch.delenv("XDG_DATA_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert user_materials.folder() == tmp_path / "home" / ".local/share/vislight/materials"


def test_add_list_evaluate_remove(folder, merl_table_file):
    assert user_materials.names() == [] and measured_data.materials("user") == []
    dest = user_materials.add(merl_table_file, "my-lobe")
    assert dest == folder / "my-lobe.binary" and dest.read_bytes() == merl_table_file.read_bytes()
    assert sorted(p.name for p in folder.iterdir()) == ["my-lobe.binary"]  # no temporary file
    m = measured_data.material("my-lobe")
    assert (m.source, m.path) == ("user", dest)
    assert [x.name for x in measured_data.materials("user")] == ["my-lobe"]
    assert measured_data.materials()[-1] == m and len(measured_data.materials()) == 160
    # its BRDF is the table's (the lookup, horizon fades), its colour the albedo at the normal
    n, l, v = np.array([0.0, 0.0, 1.0]), np.array([0.3, 0.1, 0.9]), np.array([-0.2, 0.4, 0.8])
    l, v = l / np.linalg.norm(l), v / np.linalg.norm(v)
    x = measured_data.hd_inputs(n, l, v)
    th, td, pd = merl_table.angles(x)
    ih, i_d, ip = merl_table.indices(th, td, pd)
    c = [a[i] for a, i in zip(merl_table.bin_centres(), (ih, i_d, ip))]
    np.testing.assert_allclose(
        measured_data.material_brdf("my-lobe", n, l, v), merl_analytic(*c), 1e-6
    )
    assert m.albedo[0] > m.albedo[1] > m.albedo[2] > 0.12  # kd (0.55, 0.35, 0.12) + the lobe
    assert measured_data.material_digest("my-lobe").startswith("merl-")
    with pytest.raises(measured_data.UnknownMaterialError, match="is a MERL table"):
        measured_data.load().weights_of("my-lobe")
    # the measured model's choices, read again
    try:
        assert "my-lobe" in refresh_materials() and Measured.resolve({"material": "my-lobe"})
    finally:
        user_materials.remove("my-lobe")
        refresh_materials()
    assert "my-lobe" not in Measured.params[0].choices
    assert list(folder.iterdir()) == []
    with pytest.raises(measured_data.UnknownMaterialError, match="unknown measured material"):
        measured_data.material("my-lobe")


def test_names_are_checked_and_not_taken(folder, merl_table_file):
    for bad in ("Bad", "a b", "-x", "x--y", "1st", "x" * 65, "a.b"):
        with pytest.raises(user_materials.UserMaterialError, match="lower-case"):
            user_materials.add(merl_table_file, bad)
    shipped = tuple(m.name for m in measured_data.load().materials)
    with pytest.raises(user_materials.UserMaterialError, match="a shipped material's"):
        user_materials.add(merl_table_file, "gold_metallic_paint", shipped)  # MATERIAL_GOLD_...
    user_materials.add(merl_table_file, "mine")
    with pytest.raises(user_materials.UserMaterialError, match="remove it first"):
        user_materials.add(merl_table_file, "mine")
    with pytest.raises(user_materials.UserMaterialError, match="only in '-' and '_'"):
        user_materials.add(merl_table_file)  # analytic-lobe: fine
        user_materials.add(merl_table_file, "analytic_lobe")
    with pytest.raises(user_materials.UserMaterialError, match="no user material 'other'"):
        user_materials.remove("other")
    assert user_materials.names() == ["analytic-lobe", "mine"]


def test_a_table_damaged_in_the_folder_is_left_out_with_one_line(folder, merl_table_file):
    user_materials.add(merl_table_file, "fine")
    folder.joinpath("broken.binary").write_bytes(b"\0" * 100)
    assert [m.name for m in measured_data.materials("user")] == ["fine"]
    try:
        assert refresh_materials()[-1] == "fine"  # not offered by the measured model either
    finally:
        user_materials.remove("fine")
        refresh_materials()
    (line,) = user_materials.problems()
    assert "'broken'" in line and "not a MERL table" in line and "\n" not in line
    with pytest.raises(merl_table.MerlTableError, match="dimensions"):
        measured_data.material("broken")


def test_a_file_used_directly(merl_table_file, tmp_path):
    m = measured_data.file_material(merl_table_file)
    assert (m.name, m.source, m.path) == ("analytic-lobe", "merl-binary", merl_table_file)
    with pytest.raises(merl_table.MerlTableError, match="cannot be read"):
        measured_data.file_material(tmp_path / "none.binary")
