"""vislight: analyse meshes under local lighting models, side by side.

The core (this package minus :mod:`vislight.ui`) never imports Qt.
"""

__version__ = "0.1.0"
