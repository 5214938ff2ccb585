"""The bad-input catalogue (a package, so that its module names never clash with others)."""
