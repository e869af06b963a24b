"""Viewers of plans: the self-contained HTML replay of a result folder (`write_replay`).

Nothing in the kernel or the planner knows about this package; it reads result folders (and
`sidestep.viz.record` adds the scene arrays they hold for it).
"""

from sidestep.viz.replay import REPLAY_FILE, replay_html, write_replay

__all__ = ["REPLAY_FILE", "replay_html", "write_replay"]
