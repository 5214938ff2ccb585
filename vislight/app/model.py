"""The old name of :mod:`vislight.app.state` (``from vislight.app.model import AppModel`` in
scripts written before it moved); new code imports :mod:`vislight.app.state`."""

from vislight.app.state import AppModel, Event, EventKind, kept_values

__all__ = ["AppModel", "Event", "EventKind", "kept_values"]
