"""Path optimizers (HPP's ``PathOptimizer``): they shorten a valid path, keeping it valid."""

from .random_shortcut import RandomShortcut, RandomShortcutOptions

__all__ = ["RandomShortcut", "RandomShortcutOptions"]
