"""The app's fixtures (tests/qt_helpers.py)."""

from qt_helpers import make_main_window  # noqa: F401 - the fixture
