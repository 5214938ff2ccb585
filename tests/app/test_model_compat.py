"""vislight.app.model, the old name of vislight.app.state: scripts written before the move
keep working, with the very same objects."""

from __future__ import annotations

import vislight.app.model as old
import vislight.app.state as state


def test_every_public_name_of_the_old_module_is_the_states_own_object():
    assert old.__all__ == ["AppModel", "Event", "EventKind", "kept_values"]
    for name in old.__all__:
        assert getattr(old, name) is getattr(state, name), name
    public = {n for n in vars(old) if n.isidentifier() and not n.startswith("_")}
    assert public == set(old.__all__)  # nothing else public to drift from the state


def test_the_old_import_still_builds_an_app_model():
    from vislight.app.model import AppModel

    assert AppModel is state.AppModel and AppModel.__module__ == "vislight.app.state"
