"""Viewers of plans: the self-contained HTML replay of a result folder, or of several of one
scenario overlaid (`write_replay`).

Nothing in the kernel or the planner knows about this package; it reads result folders (and
`sidestep.viz.record` adds the scene arrays they hold for it).
"""

from sidestep.viz.replay import COMPARE_FILE, REPLAY_FILE, replay_html, write_replay

__all__ = ["COMPARE_FILE", "REPLAY_FILE", "replay_html", "write_replay"]
