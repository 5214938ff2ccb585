"""The app's state and logic, without Qt: the session, its changes, plugin folders."""
