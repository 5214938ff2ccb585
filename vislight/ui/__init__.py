"""Qt user interface (the desktop app). All Qt code of vislight lives here."""
