"""Reports of a planned trajectory: the PNG figures of `sidestep.report.figures`."""
